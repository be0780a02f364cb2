"""Meshes the way they come: shells wound inside out, and models stored Z-up.

``points`` (V, 3) float64, ``faces`` (F, 3) int64, ``normals`` (V, 3) unit or zero, as in
:mod:`shvis.mesh.normals`. A *shell* is a connected component of faces sharing vertices.

Orientation modes (``--orient``):

``"auto"``  every closed shell (no boundary edges) whose signed volume is negative -- its
            faces wound inward, its normals pointing in, so every ray is blocked and AO is
            0 -- is turned over (faces rewound, normals negated); an open shell is turned
            over when rays from its faces escape the whole scene clearly more often
            against the faces' normals than along them (:func:`open_shells_inward`);
``"keep"``  nothing changes (inward shells are still counted and warned about);
``"flip"``  every shell is turned over.

Up axes (``--up``): ``"y"`` keeps the data; ``"z"`` turns Z-up data into shvis' Y-up world
with ``Rx(-90 deg)``: ``(x, y, z) -> (x, z, -y)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from shvis.mesh.rays import RayScene, surface_origins

ORIENT_MODES: tuple[str, ...] = ("auto", "keep", "flip")
UP_AXES: tuple[str, ...] = ("y", "z")
#: Faces sampled per open shell for the outside test, and the escape-rate margin that
#: must separate the two sides before a shell is turned (a flat sheet ties: kept).
OPEN_SHELL_SAMPLES = 512
OPEN_SHELL_MARGIN = 0.15

#: Z-up data to the Y-up world: ``Rx(-90 deg)``.
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Orientation:
    """What :func:`orient` found and did."""

    shells: int
    closed_shells: int
    inward_closed_shells: int
    flipped_shells: int
    inward_open_shells: int = 0

    def warning(self, mode: str) -> str | None:
        """One line for the user, or None when there is nothing to say."""
        open_shells = self.shells - self.closed_shells
        counts, reasons = [], []
        if self.inward_closed_shells:
            counts.append(f"{self.inward_closed_shells} of {self.closed_shells} closed shells")
            reasons.append("closed: signed volume < 0")
        if self.inward_open_shells:
            counts.append(f"{self.inward_open_shells} of {open_shells} open shells")
            reasons.append("open: rays escape behind their faces")
        found, why = " and ".join(counts), "; ".join(reasons)
        if mode == "auto" and self.flipped_shells:
            return f"turned {found} right side out ({why}); --orient keep leaves them"
        if mode == "keep" and counts:
            return (
                f"{found} are wound inward ({why}): their normals point in and they will "
                "bake black; --orient auto turns them"
            )
        if mode == "flip":
            return f"turned all {self.shells} shells over (--orient flip)"
        return None


def face_shells(faces: np.ndarray, n_points: int) -> np.ndarray:
    """Shell label (F,) of every face: connected components through shared vertices."""
    if len(faces) == 0:
        return np.zeros(0, dtype=np.int64)
    rows = np.repeat(faces[:, 0], 2)
    cols = faces[:, 1:].ravel()
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_points, n_points))
    _, vertex_label = connected_components(graph, directed=False)
    return vertex_label[faces[:, 0]]


def signed_volumes(points: np.ndarray, faces: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Signed volume per shell label, ``(1/6) sum a . (b x c)`` (positive: wound outward)."""
    a, b, c = (points[faces[:, k]] for k in range(3))
    centre = points.mean(axis=0)  # about the centre: less cancellation far from the origin
    per_face = np.einsum("ij,ij->i", a - centre, np.cross(b - centre, c - centre)) / 6.0
    return np.bincount(labels, weights=per_face, minlength=labels.max() + 1 if len(labels) else 0)


def closed_shells(faces: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Boolean per shell label: True where the shell has no boundary edge."""
    n_shells = labels.max() + 1 if len(labels) else 0
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    edge_label = np.tile(labels, 3)
    _, inverse, counts = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    boundary = counts[inverse.ravel()] == 1
    open_shell = np.bincount(edge_label[boundary], minlength=n_shells) > 0
    return ~open_shell


def orient(
    points: np.ndarray, faces: np.ndarray, normals: np.ndarray, mode: str = "auto"
) -> tuple[np.ndarray, np.ndarray, Orientation]:
    """Faces and normals with inward shells turned per ``mode``; and what was found."""
    if mode not in ORIENT_MODES:
        raise ValueError(f"orient must be one of {', '.join(ORIENT_MODES)}, got {mode!r}")
    labels = face_shells(faces, len(points))
    n_shells = int(labels.max() + 1) if len(labels) else 0
    closed = closed_shells(faces, labels)
    inward_closed = closed & (signed_volumes(points, faces, labels) < 0)
    inward_open = open_shells_inward(points, faces, labels, ~closed)
    inward = inward_closed | inward_open
    turn = np.ones(n_shells, bool) if mode == "flip" else (inward if mode == "auto" else None)
    faces, normals = faces.copy(), normals.copy()
    flipped = 0
    if turn is not None and turn.any():
        face_turn = turn[labels]
        faces[face_turn] = faces[face_turn][:, [0, 2, 1]]
        vertices = np.unique(faces[face_turn])
        normals[vertices] = -normals[vertices]
        flipped = int(turn.sum())
    found = Orientation(
        n_shells, int(closed.sum()), int(inward_closed.sum()), flipped, int(inward_open.sum())
    )
    return faces, normals, found


def open_shells_inward(
    points: np.ndarray, faces: np.ndarray, labels: np.ndarray, is_open: np.ndarray
) -> np.ndarray:
    """Boolean per shell label: an open shell whose faces look inward.

    From up to :data:`OPEN_SHELL_SAMPLES` faces of each open shell, one ray leaves the
    centroid along the face's winding normal and one against it; a ray *escapes* when its
    first hit is not on its own shell. An outward surface lets more rays escape on its
    front than on its back (a bowl's outside sees the sky; its inside sees itself), so a
    shell is inward when its back-side escape rate beats the front by
    :data:`OPEN_SHELL_MARGIN`. Only the shell's own faces count as blocking: two sheets
    facing each other (a disc over a floor) are each a tie and kept. Closed shells
    (``is_open`` False) are never marked here.
    """
    inward = np.zeros(len(is_open), dtype=bool)
    open_ids = np.flatnonzero(is_open)
    if open_ids.size == 0:
        return inward
    candidates = np.flatnonzero(is_open[labels])
    shuffled = np.random.default_rng(0).permutation(candidates)
    grouped = shuffled[np.argsort(labels[shuffled], kind="stable")]
    group_label = labels[grouped]
    first = np.searchsorted(group_label, group_label, side="left")
    sample = grouped[np.arange(len(grouped)) - first < OPEN_SHELL_SAMPLES]
    a, b, c = (points[faces[sample, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    length = np.linalg.norm(normal, axis=1)
    good = length > 0
    sample, normal = sample[good], normal[good] / length[good, None]
    centroid = (a[good] + b[good] + c[good]) / 3.0
    scale = float(np.ptp(points, axis=0).max()) or 1.0
    shell = labels[sample]
    scene = RayScene(points, faces)
    try:
        front_free, back_free = (
            _leaves_own_shell(
                scene,
                surface_origins(centroid, sign * normal, 1e-4, scale),
                sign * normal,
                shell,
                labels,
            )
            for sign in (1.0, -1.0)
        )
    finally:
        scene.close()
    count = np.maximum(np.bincount(shell, minlength=len(is_open)), 1)
    front = np.bincount(shell, weights=front_free, minlength=len(is_open)) / count
    back = np.bincount(shell, weights=back_free, minlength=len(is_open)) / count
    inward[open_ids] = back[open_ids] > front[open_ids] + OPEN_SHELL_MARGIN
    return inward


def _leaves_own_shell(scene, origins, dirs, shell, labels) -> np.ndarray:
    """True where the ray's first hit is nothing, or a face of another shell."""
    hit = np.asarray(scene.intersect(origins, dirs)["primID"])
    return (hit < 0) | (labels[np.maximum(hit, 0)] != shell)


def to_y_up(points: np.ndarray, normals: np.ndarray | None, up: str):
    """Points (and normals) of data stored with ``up`` as its up axis, in the Y-up world."""
    if up not in UP_AXES:
        raise ValueError(f"up must be one of {', '.join(UP_AXES)}, got {up!r}")
    if up == "y":
        return points, normals
    return points @ Z_UP_TO_Y_UP.T, None if normals is None else normals @ Z_UP_TO_Y_UP.T
