"""Meshes the way they come: shells wound inside out, and models stored Z-up.

``points`` (V, 3) float64, ``faces`` (F, 3) int64, ``normals`` (V, 3) unit or zero, as in
:mod:`shvis.mesh.normals`. A *shell* is a connected component of the faces of one part
(``parts``, e.g. a VRML Shape or an STL solid) sharing vertex *positions*: files that
store every face with its own corners (triangle soups: STL, many CAD exports) weld into
the shells they describe. A shell is *closed* when none of its edges is a boundary edge.

Orientation modes (``--orient``):

``"auto"``  a shell is turned over (faces rewound, normals negated) when its faces look
            inward -- their normals point in, every ray is blocked and AO is 0:

            * a closed shell whose signed volume is negative;
            * an open shell whose rays escape the shell itself clearly more often
              against the faces' normals than along them (a bowl wound inside out);
            * an open shell that is a patch of a closed surface made of several parts (an
              STL with one solid per patch) and wound against that surface, once it is
              wound consistently and outward by its signed volume.

            A shell kept although nearly all rays about its normals are blocked -- AO
            near 0: inside other geometry, or wound inward in a way the tests above
            cannot tell -- is named in the warning as doubtful;
``"keep"``  nothing changes (inward and doubtful shells are still named);
``"flip"``  every shell is turned over.

Faces the file calls two-sided (``two_sided``, VRML ``solid FALSE``) promise nothing by
their winding: in ``auto`` their shells are first wound consistently (every edge shared by
two of its faces traversed in opposite directions, from each shell's first face) and then
judged like the others.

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
#: Faces sampled per shell for the ray tests, and the rate margin that must separate the
#: two sides before a shell is turned (a flat sheet ties: kept).
OPEN_SHELL_SAMPLES = 512
OPEN_SHELL_MARGIN = 0.15
#: Fraction of the rays cosine-distributed about a shell's normals (1 - its AO, roughly)
#: that must be blocked by the scene for the shell to be named as doubtful when no test
#: turns it.
ENCLOSED_BLOCKED = 0.95
#: A closed surface of several parts encloses nothing when its volume is below this many
#: bounding-box diagonals times its area (two copies of a sheet back to back): not wound.
FLAT_THICKNESS = 1e-6
#: Parts named in one warning line, at most.
NAMED_PARTS = 8

#: Z-up data to the Y-up world: ``Rx(-90 deg)``.
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _named(parts: tuple[int, ...]) -> str:
    shown = ", ".join(str(p) for p in parts[:NAMED_PARTS])
    more = f" and {len(parts) - NAMED_PARTS} more" if len(parts) > NAMED_PARTS else ""
    return f"part{'s' if len(parts) > 1 else ''} {shown}{more}"


@dataclass(frozen=True)
class Orientation:
    """What :func:`orient` found and did; parts are ``part_id`` values, sorted."""

    shells: int
    closed_shells: int
    inward_closed_shells: int
    flipped_shells: int
    inward_open_shells: int = 0
    inward_patch_shells: int = 0
    inward_parts: tuple[int, ...] = ()
    doubtful_parts: tuple[int, ...] = ()
    two_sided_parts: tuple[int, ...] = ()

    @property
    def inward_shells(self) -> int:
        """Shells found wound inward, by any of the three tests."""
        return self.inward_closed_shells + self.inward_open_shells + self.inward_patch_shells

    def warnings(self, mode: str) -> list[str]:
        """Lines for the user (empty when there is nothing to say)."""
        open_shells = self.shells - self.closed_shells
        counts, reasons = [], []
        if self.inward_closed_shells:
            counts.append(f"{self.inward_closed_shells} of {self.closed_shells} closed shells")
            reasons.append("closed: signed volume < 0")
        open_inward = self.inward_open_shells + self.inward_patch_shells
        if open_inward:
            counts.append(f"{open_inward} of {open_shells} open shells")
        if self.inward_open_shells:
            reasons.append("open: rays escape behind their faces")
        if self.inward_patch_shells:
            reasons.append("open: wound against the closed surface their parts make")
        found, why = " and ".join(counts), "; ".join(reasons)
        where = f", {_named(self.inward_parts)}" if self.inward_parts else ""
        lines = []
        if mode == "auto" and self.flipped_shells:
            lines.append(f"turned {found} right side out ({why}{where}); --orient keep leaves them")
        elif mode == "keep" and counts:
            lines.append(
                f"{found} are wound inward ({why}{where}): their normals point in and they "
                "will bake black; --orient auto turns them"
            )
        elif mode == "flip":
            lines.append(f"turned all {self.shells} shells over (--orient flip)")
        if self.doubtful_parts and mode != "flip":
            lines.append(
                f"{_named(self.doubtful_parts)}: over {ENCLOSED_BLOCKED:.0%} of the rays about "
                "their normals are blocked, AO near 0 (inside other geometry, or wound "
                "inward?); kept -- --orient flip turns every shell"
            )
        if self.two_sided_parts:
            lines.append(
                f"{_named(self.two_sided_parts)} two-sided (solid FALSE): winding "
                + ("made consistent, then oriented" if mode == "auto" else "not trusted")
            )
        return lines


def _row_ids(rows: np.ndarray) -> np.ndarray:
    """(N,) int64 ids, equal exactly where two rows of ``rows`` (N, K) are equal."""
    if len(rows) == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.lexsort(rows.T[::-1])
    ordered = rows[order]
    starts = np.concatenate([[True], (ordered[1:] != ordered[:-1]).any(axis=1)])
    ids = np.empty(len(rows), dtype=np.int64)
    ids[order] = np.cumsum(starts) - 1
    return ids


def _pair_ids(first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ids of (first, second) int pairs (equal where both are) and each id's count."""
    key = first.astype(np.int64) * (int(second.max()) + 1 if len(second) else 1) + second
    _, ids, counts = np.unique(key, return_inverse=True, return_counts=True)
    return ids.ravel(), counts


def welded_corners(
    points: np.ndarray, faces: np.ndarray, parts: np.ndarray | None = None
) -> np.ndarray:
    """(F, 3) corner ids equal where two corners share a part and an exact position."""
    position = _row_ids(np.asarray(points))[faces.reshape(-1)]
    if parts is None or len(faces) == 0:
        return position.reshape(-1, 3)
    part = np.repeat(np.asarray(parts, dtype=np.int64), 3)
    return _pair_ids(part - part.min(), position)[0].reshape(-1, 3)


def face_shells(faces: np.ndarray, n_points: int) -> np.ndarray:
    """Shell label (F,) of every face: connected components through shared vertices."""
    if len(faces) == 0:
        return np.zeros(0, dtype=np.int64)
    rows = np.repeat(faces[:, 0], 2)
    cols = faces[:, 1:].ravel()
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_points, n_points))
    _, vertex_label = connected_components(graph, directed=False)
    _, label = np.unique(vertex_label[faces[:, 0]], return_inverse=True)
    return label.ravel().astype(np.int64)


def signed_volumes(points: np.ndarray, faces: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Signed volume per shell label, ``(1/6) sum a . (b x c)`` (positive: wound outward)."""
    a, b, c = (points[faces[:, k]] for k in range(3))
    centre = points.mean(axis=0)  # about the centre: less cancellation far from the origin
    per_face = np.einsum("ij,ij->i", a - centre, np.cross(b - centre, c - centre)) / 6.0
    return np.bincount(labels, weights=per_face, minlength=labels.max() + 1 if len(labels) else 0)


def _edges(faces: np.ndarray) -> np.ndarray:
    """(3F, 2) directed edges, face after face in blocks: all first edges, then seconds..."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def closed_shells(faces: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Boolean per shell label: True where the shell has no boundary edge."""
    n_shells = labels.max() + 1 if len(labels) else 0
    edges = np.sort(_edges(faces), axis=1)
    edge_label = np.tile(labels, 3)
    inverse, counts = _pair_ids(edges[:, 0], edges[:, 1])
    boundary = counts[inverse] == 1
    open_shell = np.bincount(edge_label[boundary], minlength=n_shells) > 0
    return ~open_shell


def consistent_winding(corners: np.ndarray, which: np.ndarray) -> np.ndarray:
    """Boolean (F,): faces to rewind so that the ``which`` faces' windings agree.

    The lowest face of each connected group of ``which`` faces stays; across every edge
    shared by exactly two of them (``corners``: welded ids) a face that runs the edge the
    same way as its neighbour is turned relative to it. Non-manifold edges (three or more
    faces) do not propagate; a face of a non-orientable group (a Moebius strip) that both
    ways reach stays.
    """
    turn = np.zeros(len(corners), dtype=bool)
    chosen = np.flatnonzero(which)
    if chosen.size == 0:
        return turn
    sub = corners[chosen]
    directed = _edges(sub)
    face_of = np.tile(np.arange(len(sub)), 3)
    key = np.sort(directed, axis=1)
    edge_id, counts = _pair_ids(key[:, 0], key[:, 1])
    order = np.argsort(edge_id, kind="stable")
    pair = order[np.repeat(counts == 2, counts)].reshape(-1, 2)  # the two uses of each edge
    a, b = pair[:, 0], pair[:, 1]
    same_way = directed[a, 0] == directed[b, 0]
    fa, fb, n = face_of[a], face_of[b], len(sub)
    # (face, turned?) states: node f is f kept, node n + f is f turned; an edge run the same
    # way by both faces links opposite states, else equal ones
    rows = np.concatenate([fa, fa + n])
    cols = np.concatenate([np.where(same_way, fb + n, fb), np.where(same_way, fb, fb + n)])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(2 * n, 2 * n))
    _, state = connected_components(graph, directed=False)
    faces_graph = coo_matrix((np.ones(len(fa)), (fa, fb)), shape=(n, n))
    _, group = connected_components(faces_graph, directed=False)
    root = np.full(group.max() + 1, n)
    np.minimum.at(root, group, np.arange(n))
    kept_root_state = state[root[group]]  # the group's first face stays as it is
    flipped = (state[n + np.arange(n)] == kept_root_state) & (state[:n] != kept_root_state)
    turn[chosen] = flipped
    return turn


def orient(
    points: np.ndarray,
    faces: np.ndarray,
    normals: np.ndarray,
    mode: str = "auto",
    parts: np.ndarray | None = None,
    two_sided: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, Orientation]:
    """Faces and normals with inward shells turned per ``mode``; and what was found.

    ``parts`` (F,) int: the part of each face (none: one part); shells never cross parts.
    ``two_sided`` (F,) bool: faces whose winding the file does not vouch for.
    """
    if mode not in ORIENT_MODES:
        raise ValueError(f"orient must be one of {', '.join(ORIENT_MODES)}, got {mode!r}")
    part = np.zeros(len(faces), np.int64) if parts is None else np.asarray(parts, np.int64)
    loose = np.zeros(len(faces), bool) if two_sided is None else np.asarray(two_sided, bool)
    faces, normals = faces.copy(), normals.copy()
    corners = welded_corners(points, faces, part)
    if mode == "auto" and loose.any():
        rewind = consistent_winding(corners, loose)
        _turn(faces, normals, rewind)
        corners[rewind] = corners[rewind][:, [0, 2, 1]]
    labels = face_shells(corners, int(corners.max()) + 1 if len(corners) else 0)
    n_shells = int(labels.max() + 1) if len(labels) else 0
    closed = closed_shells(corners, labels)
    inward_closed = closed & (signed_volumes(points, faces, labels) < 0)
    sides = ray_sides(points, faces, labels)
    inward_open = ~closed & (sides.back_free > sides.front_free + OPEN_SHELL_MARGIN)
    inward_patch = ~closed & ~inward_open & _against_their_closure(points, faces, labels)
    inward = inward_closed | inward_open | inward_patch
    doubtful = (sides.hemisphere_blocked >= ENCLOSED_BLOCKED) & ~inward
    turn = np.ones(n_shells, bool) if mode == "flip" else (inward if mode == "auto" else None)
    flipped = 0
    if turn is not None and turn.any():
        _turn(faces, normals, turn[labels])
        flipped = int(turn.sum())

    def parts_of(shell_mask: np.ndarray) -> tuple[int, ...]:
        return tuple(int(p) for p in np.unique(part[shell_mask[labels]]))

    found = Orientation(
        n_shells,
        int(closed.sum()),
        int(inward_closed.sum()),
        flipped,
        int(inward_open.sum()),
        int(inward_patch.sum()),
        parts_of(inward),
        parts_of(doubtful),
        tuple(int(p) for p in np.unique(part[loose])),
    )
    return faces, normals, found


def _against_their_closure(points: np.ndarray, faces: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Boolean per shell label: most of its faces wound against its closed surface.

    That is where shells of several parts weld (across parts) into one closed surface.
    Such a surface is wound consistently (:func:`consistent_winding`), outward by its
    signed volume; a shell is marked when over half its faces would then be rewound. A
    surface that encloses nothing (volume below :data:`FLAT_THICKNESS` diagonals times its
    area: the two copies of a two-sided sheet) has no outward and marks nothing.
    """
    n_shells = int(labels.max() + 1) if len(labels) else 0
    marked = np.zeros(n_shells, dtype=bool)
    corners = welded_corners(points, faces)
    group = face_shells(corners, int(corners.max()) + 1 if len(corners) else 0)
    n_groups = int(group.max() + 1) if len(group) else 0
    shells_per_group = np.bincount(np.unique(np.column_stack([group, labels]), axis=0)[:, 0])
    joined = closed_shells(corners, group) & (shells_per_group[:n_groups] > 1)
    in_joined = joined[group]
    if not in_joined.any():
        return marked
    rewind = consistent_winding(corners, in_joined)
    wound = faces.copy()
    wound[rewind] = wound[rewind][:, [0, 2, 1]]
    volume = signed_volumes(points, wound, group)
    # two copies of one sheet back to back weld into a "closed" surface that holds nothing
    # (a two-sided sheet): no outward to wind it to
    a, b, c = (points[wound[:, k]] for k in range(3))
    area = np.bincount(
        group, weights=0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1), minlength=n_groups
    )
    diag = float(np.linalg.norm(np.ptp(points, axis=0))) if len(points) else 0.0
    holds = np.abs(volume) > FLAT_THICKNESS * diag * area
    outward = volume >= 0
    rewind = np.where(in_joined & holds[group], rewind ^ ~outward[group], False)
    share = np.bincount(labels, weights=rewind, minlength=n_shells)
    marked = share > 0.5 * np.bincount(labels, minlength=n_shells)
    return marked


def _turn(faces: np.ndarray, normals: np.ndarray, face_turn: np.ndarray) -> None:
    """Rewind the ``face_turn`` faces and negate their vertices' normals, in place."""
    if not face_turn.any():
        return
    faces[face_turn] = faces[face_turn][:, [0, 2, 1]]
    vertices = np.unique(faces[face_turn])
    normals[vertices] = -normals[vertices]


@dataclass(frozen=True)
class RaySides:
    """Per shell label, ray rates over its sampled faces.

    Rays along (``front``) and against (``back``) the winding normals: ``*_free`` first
    hit nothing or another shell; ``hemisphere_blocked``: of
    rays cosine-distributed about the normals, those that hit anything (1 - AO, roughly).
    """

    front_free: np.ndarray
    back_free: np.ndarray
    hemisphere_blocked: np.ndarray


def ray_sides(points: np.ndarray, faces: np.ndarray, labels: np.ndarray) -> RaySides:
    """The ray rates of every shell, from up to :data:`OPEN_SHELL_SAMPLES` faces each.

    One ray leaves each sampled face's centroid along the face's winding normal and one
    against it. An outward surface lets more rays out on its front than on its back (a
    bowl's outside sees the sky; its inside sees itself); a shell wound inward has its
    front rays blocked. Counting only the shell's own faces as blocking (``*_free``), two
    sheets facing each other (a disc over a floor) are each a tie.
    """
    n_shells = int(labels.max() + 1) if len(labels) else 0
    zeros = np.zeros(n_shells)
    if n_shells == 0:
        return RaySides(zeros, zeros, zeros)
    shuffled = np.random.default_rng(0).permutation(len(faces))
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
        hits = [
            np.asarray(
                scene.intersect(surface_origins(centroid, side, 1e-4, scale), direction)["primID"]
            )  # each ray starts lifted off the face on the side it leaves by
            for side, direction in (
                (normal, normal),
                (-normal, -normal),
                (normal, cosine_directions(normal)),
            )
        ]
    finally:
        scene.close()
    count = np.maximum(np.bincount(shell, minlength=n_shells), 1)

    def rate(flags: np.ndarray) -> np.ndarray:
        return np.bincount(shell, weights=flags, minlength=n_shells) / count

    free = [rate((hit < 0) | (labels[np.maximum(hit, 0)] != shell)) for hit in hits]
    return RaySides(free[0], free[1], rate(hits[2] >= 0))


def cosine_directions(normals: np.ndarray, seed: int = 0) -> np.ndarray:
    """(N, 3) unit directions, one per unit normal, cosine-distributed about it (seeded)."""
    u1, u2 = np.random.default_rng(seed).random((2, len(normals)))
    radius, angle = np.sqrt(u1), 2.0 * np.pi * u2
    helper = np.where(np.abs(normals[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    tangent = np.cross(normals, helper)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    bitangent = np.cross(normals, tangent)
    return (
        (radius * np.cos(angle))[:, None] * tangent
        + (radius * np.sin(angle))[:, None] * bitangent
        + np.sqrt(1.0 - u1)[:, None] * normals
    )


def to_y_up(points: np.ndarray, normals: np.ndarray | None, up: str):
    """Points (and normals) of data stored with ``up`` as its up axis, in the Y-up world."""
    if up not in UP_AXES:
        raise ValueError(f"up must be one of {', '.join(UP_AXES)}, got {up!r}")
    if up == "y":
        return points, normals
    return points @ Z_UP_TO_Y_UP.T, None if normals is None else normals @ Z_UP_TO_Y_UP.T
