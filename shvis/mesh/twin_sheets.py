"""Two-sided sheets written as two copies: back-to-back twins set a hair apart.

CAD and CFD exports often store a thin sheet (a fairing, a mud guard, a radiator fin) as
two coincident surfaces wound opposite ways, one per side (OpenFOAM's motorbike calls the
back copies ``*-shadow``). Both copies are right -- each side has its own light, the
outer bright and the inner dark -- but at the same place the rasteriser's depth test picks
between them pixel by pixel (their depths differ only by rounding, and more where their
triangulations differ): the sheet shows salt-and-pepper speckles of its back side.

A vertex is a *twin* when another vertex has the same position (to :data:`WELD_DIGITS`
digits of the bounding box) and a normal pointing the other way (their dot product below
-1/2): the two sides of a sheet whose copies share their corners, however each copy is
triangulated. :func:`separate_twin_sheets` moves every twin :data:`TWIN_GAP` bounding-box
diagonals along its own normal, so each side lies a hair in front of the other where it
faces the viewer and the depth test keeps the side that faces the eye. The gap (1e-6 of
the diagonal, 2.5 micrometres on a 2.5 m motorbike) is a hundredth of the rays' start
offset (1e-4): the bake sees the same scene. Copies meshed with different corners are not
found (nothing in the file says they are one sheet).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: How far each side of a twin sheet is moved along its normal, in bounding-box diagonals.
TWIN_GAP = 1e-6
#: Corner positions are compared after rounding to this many digits of the bounding box.
WELD_DIGITS = 9


@dataclass(frozen=True)
class TwinSheets:
    """What :func:`separate_twin_sheets` found: the twin ``vertices`` it moved."""

    vertices: int = 0

    def warnings(self) -> list[str]:
        """One line when there were twins, for the mesh's warning."""
        if not self.vertices:
            return []
        return [
            f"{self.vertices} vertices are back-to-back twins (a two-sided sheet stored as two "
            f"copies): each side moved {TWIN_GAP:g} diagonals along its normal so that the "
            "side facing the eye is drawn, not a speckle of both"
        ]


def twin_vertices(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(V,) bool: vertices with a back-to-back twin (same position, opposite normal)."""
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    low, high = points.min(axis=0), points.max(axis=0)
    scale = float(np.max(high - low)) or 1.0
    key = np.round((points - low) / scale * 10**WELD_DIGITS).astype(np.int64)
    _, group, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    group = group.ravel()
    twin = np.zeros(len(points), dtype=bool)
    order = np.argsort(group, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)])
    pairs = np.flatnonzero(counts == 2)  # the usual case, in one go
    a, b = order[starts[pairs]], order[starts[pairs] + 1]
    back = np.einsum("ij,ij->i", normals[a], normals[b]) < -0.5
    twin[a[back]] = twin[b[back]] = True
    for g in np.flatnonzero(counts > 2):  # rarer: three or more corners at one place
        members = order[starts[g] : starts[g + 1]]
        dots = normals[members] @ normals[members].T
        twin[members[(dots < -0.5).any(axis=1)]] = True
    return twin


def separate_twin_sheets(points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, TwinSheets]:
    """``points`` with twin vertices moved :data:`TWIN_GAP` diagonals along ``normals``.

    ``points`` (V, 3), ``normals`` (V, 3) unit vertex normals (as
    :func:`shvis.mesh.io.load_mesh` holds them after orienting). Returns new points and what
    was found; a mesh without twins comes back as it was (the same array).
    """
    twin = twin_vertices(points, normals)
    if not twin.any():
        return points, TwinSheets()
    moved = np.array(points, dtype=np.float64, copy=True)
    diag = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    moved[twin] += TWIN_GAP * diag * normals[twin]
    return moved, TwinSheets(vertices=int(twin.sum()))
