"""Keyframed transfer for a moving part (thesis 4.1.2, 4.2.1: the closing car door).

Parts that move relative to each other shadow each other, which no per-object transfer can
show. :func:`bake_keyframes` bakes the *whole* assembly at K poses of one part (a
:class:`Hinge` angle); :meth:`KeyframeBake.at` gives the bake at any angle in between:
the part posed at that angle, and per vertex the transfer, AO and bent normal linearly
interpolated between the two nearest keyframes (exact at a keyframe). Transfers stay in
the assembly's frame of their keyframe, so interpolating a moving part's transfer also
blends two slightly turned copies of its light response -- the error that keyframe
spacing buys, measured by ``shvis bench keyframes`` against a bake at the exact pose.

:func:`compress` stores the K keyframes of each vertex as a mean plus ``k`` principal
components (PCA over the keyframes, per coefficient), so the data uploaded stays bounded
as K grows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.bake.traced import BakeCancelled, CancelFn, ProgressFn
from shvis.bake.transfer import bake
from shvis.mesh.io import prepare_mesh


@dataclass(frozen=True)
class Hinge:
    """A rotation of one part about the axis through ``point`` along unit ``axis``.

    Angles are in degrees, right-handed about ``axis``; angle 0 is the mesh as given.
    """

    point: np.ndarray
    axis: np.ndarray

    def matrix(self, angle_deg: float) -> np.ndarray:
        """The 3 x 3 rotation by ``angle_deg`` about the axis (Rodrigues)."""
        k = np.asarray(self.axis, float) / np.linalg.norm(self.axis)
        a = np.radians(angle_deg)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K

    def pose(self, mesh: pv.PolyData, part: int, angle_deg: float) -> pv.PolyData:
        """A copy of ``mesh`` with part ``part``'s points and normals turned by the angle."""
        out = mesh.copy(deep=True)
        moving = np.asarray(mesh.point_data["part_id"]) == part
        R = self.matrix(angle_deg)
        p = np.asarray(mesh.points, float)
        out.points[moving] = (p[moving] - self.point) @ R.T + self.point
        normals = np.asarray(mesh.point_data["Normals"], float).copy()
        normals[moving] = normals[moving] @ R.T
        out.point_data["Normals"] = normals
        return out


def hinged_box(size: float = 1.0, resolution: int = 24) -> tuple[pv.PolyData, Hinge]:
    """An open box (floor and four walls, part 0) with a lid (part 1) hinged on one top edge.

    The box spans ``[-size/2, size/2]`` in x and z and ``[0, size]`` in y; the lid lies on
    the opening at angle 0 (closed) and opens by turning about the edge ``z = -size/2,
    y = size`` (positive angles lift its far side).
    """
    h = size / 2

    def plane(center, direction) -> pv.PolyData:
        return pv.Plane(
            center=center,
            direction=direction,
            i_size=size,
            j_size=size,
            i_resolution=resolution,
            j_resolution=resolution,
        )

    sides = [
        plane((0, 0, 0), (0, 1, 0)),  # floor
        plane((h, h, 0), (-1, 0, 0)),
        plane((-h, h, 0), (1, 0, 0)),
        plane((0, h, h), (0, 0, -1)),
        plane((0, h, -h), (0, 0, 1)),
    ]
    box = pv.merge([s.triangulate() for s in sides], merge_points=True)
    lid = plane((0, size + 1e-3, 0), (0, 1, 0))
    box, lid = box.triangulate(), lid.triangulate()
    merged = box.merge(lid, merge_points=False)
    merged = pv.PolyData(merged.points, merged.faces)
    merged.cell_data["part_id"] = np.concatenate(
        [np.zeros(box.n_cells, int), np.ones(lid.n_cells, int)]
    )
    # the box faces inward on purpose: it is its inside that the lid shadows
    mesh = prepare_mesh(merged, "hinged box", keep_order=False, orient="keep", warn=False)
    return mesh, Hinge(np.array([0.0, size, -h]), np.array([-1.0, 0.0, 0.0]))


@dataclass
class KeyframeBake:
    """Bakes of an assembly at ``angles`` (K,) of ``part`` about ``hinge``.

    ``transfer`` (K, N, n) float32, ``ao`` (K, N), ``bent`` (K, N, 3); ``mesh`` the
    assembly as given (angle 0 of the hinge).
    """

    mesh: pv.PolyData
    part: int
    hinge: Hinge
    angles: np.ndarray
    transfer: np.ndarray
    ao: np.ndarray
    bent: np.ndarray
    settings: dict

    def bracket(self, angle_deg: float) -> tuple[int, int, float]:
        """Keyframes ``(i, j)`` around ``angle_deg`` and the weight ``t`` of ``j`` (clamped)."""
        a = np.clip(angle_deg, self.angles.min(), self.angles.max())
        j = int(np.clip(np.searchsorted(self.angles, a), 1, len(self.angles) - 1))
        i = j - 1
        span = self.angles[j] - self.angles[i]
        return i, j, float((a - self.angles[i]) / span) if span else 0.0

    def subset(self, angles: Sequence[float]) -> KeyframeBake:
        """The keyframes at ``angles`` only (each must be one of :attr:`angles`)."""
        index = np.searchsorted(self.angles, angles)
        index = np.minimum(index, len(self.angles) - 1)
        if not np.allclose(self.angles[index], angles):
            raise ValueError(f"not all of {list(angles)} are keyframes")
        return KeyframeBake(
            self.mesh,
            self.part,
            self.hinge,
            self.angles[index],
            self.transfer[index],
            self.ao[index],
            self.bent[index],
            self.settings,
        )

    def at(self, angle_deg: float) -> pv.PolyData:
        """The assembly posed at ``angle_deg`` with its interpolated bake (a baked mesh)."""
        if len(self.angles) == 1:
            i = j = 0
            t = 0.0
        else:
            i, j, t = self.bracket(angle_deg)
        posed = self.hinge.pose(self.mesh, self.part, angle_deg)
        transfer = ((1 - t) * self.transfer[i] + t * self.transfer[j]).astype(np.float32)
        ao = ((1 - t) * self.ao[i] + t * self.ao[j]).astype(np.float32)
        bent = (1 - t) * self.bent[i] + t * self.bent[j]
        norm = np.linalg.norm(bent, axis=1, keepdims=True)
        bent = np.where(norm > 1e-12, bent / np.maximum(norm, 1e-300), 0)
        return BakedMesh.create(posed, transfer, ao, bent, self.settings, deep=False).to_polydata()


def bake_keyframes(
    mesh: pv.PolyData,
    part: int,
    hinge: Hinge,
    angles: Sequence[float],
    progress: ProgressFn | None = None,
    cancel: CancelFn | None = None,
    **settings,
) -> KeyframeBake:
    """Bake the whole assembly at every angle (sorted) of ``part``.

    ``settings`` go to :func:`shvis.bake.bake` (lmax, mode, rays, seed, scheme, client,
    ...); ``progress(done, total)`` counts keyframes; ``cancel`` goes to each bake and is
    polled after each keyframe too: when it returns True the bake stops with
    :class:`~shvis.bake.traced.BakeCancelled`.
    """
    angles = np.sort(np.asarray(angles, dtype=np.float64))
    if len(angles) == 0:
        raise ValueError("give at least one keyframe angle")
    if part not in np.unique(BakedMesh(mesh).part_ids):
        raise ValueError(f"the assembly has no part {part}")
    bakes: list[BakedMesh] = []
    for k, angle in enumerate(angles):
        posed = hinge.pose(mesh, part, angle)
        bakes.append(BakedMesh.from_polydata(bake(posed, cancel=cancel, **settings)))
        if cancel is not None and cancel():
            raise BakeCancelled("bake cancelled")
        if progress is not None:
            progress(k + 1, len(angles))
    return KeyframeBake(
        mesh,
        part,
        hinge,
        angles,
        np.stack([b.transfer for b in bakes]),
        np.stack([b.ao for b in bakes]),
        np.stack([b.bent_normal for b in bakes]),
        bakes[0].stored_settings,
    )


@dataclass(frozen=True)
class CompressedKeyframes:
    """Each vertex's K keyframe transfers as ``mean + weights @ components`` (PCA)."""

    mean: np.ndarray  # (N, n)
    components: np.ndarray  # (k, N * n)
    weights: np.ndarray  # (K, k)

    def transfer(self) -> np.ndarray:
        """The reconstructed keyframe transfers (K, N, n)."""
        flat = self.weights @ self.components
        return self.mean[None] + flat.reshape(len(self.weights), *self.mean.shape)

    @property
    def floats(self) -> int:
        """Numbers stored: the mean, the components and the weights."""
        return self.mean.size + self.components.size + self.weights.size


def compress(keyframes: KeyframeBake, k: int) -> CompressedKeyframes:
    """The ``k`` principal components of the keyframes' transfers (exact at k = K - 1)."""
    t = keyframes.transfer.astype(np.float64)
    count = len(t)
    if not 0 <= k <= count - 1:
        raise ValueError(f"k must be in [0, {count - 1}] for {count} keyframes, got {k}")
    mean = t.mean(axis=0)
    centred = (t - mean[None]).reshape(count, -1)
    u, s, vt = np.linalg.svd(centred, full_matrices=False)
    return CompressedKeyframes(mean, vt[:k], u[:, :k] * s[:k])
