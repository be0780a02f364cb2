"""Vertex normals and mesh diagnostics for triangle meshes in (V, 3) / (F, 3) array form.

``points`` (V, 3) float64 in model units; ``faces`` (F, 3) int64 vertex indices,
counter-clockwise seen from outside (right-handed face normals point outwards).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Triangles with area below this fraction of the mean area count as degenerate.
DEGENERATE_AREA = 1e-12


def face_normals(points: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (F, 3) and face areas (F,); degenerate faces get a zero normal."""
    a, b, c = (points[faces[:, k]] for k in range(3))
    cross = np.cross(b - a, c - a)
    double_area = np.linalg.norm(cross, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(double_area[:, None] > 0, cross / double_area[:, None], 0.0)
    return n, 0.5 * double_area


def vertex_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Angle-weighted vertex normals (Thuermer & Wuethrich 1998): (V, 3), zero where undefined.

    Each face adds its unit normal times its interior angle at the vertex, so the result
    does not depend on how a surface is triangulated.
    """
    fn, _ = face_normals(points, faces)
    out = np.zeros_like(points, dtype=np.float64)
    for k in range(3):
        p0 = points[faces[:, k]]
        e1 = points[faces[:, (k + 1) % 3]] - p0
        e2 = points[faces[:, (k + 2) % 3]] - p0
        cosang = np.einsum("ij,ij->i", e1, e2) / np.maximum(
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-300
        )
        angle = np.arccos(np.clip(cosang, -1.0, 1.0))
        for axis in range(3):
            out[:, axis] += np.bincount(
                faces[:, k], weights=fn[:, axis] * angle, minlength=len(points)
            )
    norm = np.linalg.norm(out, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm[:, None] > 0, out / norm[:, None], 0.0)


@dataclass(frozen=True)
class MeshReport:
    """What loading found: counts a user should know about (nothing here is fatal)."""

    points: int
    triangles: int
    degenerate_triangles: int
    zero_normals: int
    flipped_normals: int
    non_manifold_edges: int
    boundary_edges: int
    normals_from_file: bool

    @property
    def is_closed(self) -> bool:
        """No boundary edges: rays cannot escape through holes."""
        return self.boundary_edges == 0

    def warnings(self) -> list[str]:
        """One line per problem found."""
        lines = []
        if self.degenerate_triangles:
            lines.append(f"{self.degenerate_triangles} degenerate (zero-area) triangles")
        if self.zero_normals:
            lines.append(
                f"{self.zero_normals} vertices without a defined normal "
                "(isolated or on degenerate faces; their transfer is zero)"
            )
        if self.flipped_normals:
            lines.append(f"{self.flipped_normals} vertex normals point against their faces")
        if self.non_manifold_edges:
            lines.append(f"{self.non_manifold_edges} non-manifold edges (3+ faces)")
        return lines


def edge_counts(faces: np.ndarray) -> tuple[int, int]:
    """(boundary edges, non-manifold edges) of a triangle list."""
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return int((counts == 1).sum()), int((counts > 2).sum())


def diagnose(
    points: np.ndarray, faces: np.ndarray, normals: np.ndarray, normals_from_file: bool
) -> MeshReport:
    """Count degenerate faces, zero/flipped normals and open or non-manifold edges."""
    fn, area = face_normals(points, faces)
    mean_area = area.mean() if len(area) else 0.0
    degenerate = int((area <= DEGENERATE_AREA * max(mean_area, 1e-300)).sum())
    zero = int((np.linalg.norm(normals, axis=1) < 0.5).sum())
    # a vertex normal is flipped when it disagrees with the area-weighted mean face normal
    mean_fn = np.zeros_like(points, dtype=np.float64)
    for k in range(3):
        for axis in range(3):
            mean_fn[:, axis] += np.bincount(
                faces[:, k], weights=fn[:, axis] * area, minlength=len(points)
            )
    flipped = int((np.einsum("ij,ij->i", mean_fn, normals) < 0).sum())
    boundary, non_manifold = edge_counts(faces)
    return MeshReport(
        len(points),
        len(faces),
        degenerate,
        zero,
        flipped,
        non_manifold,
        boundary,
        normals_from_file,
    )
