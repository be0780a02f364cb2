"""The rays of a traced bake: one cosine pattern per settings, turned about each normal.

Vertex ``v`` traces the pattern ``d_k`` (``settings.scheme``, ``settings.rays`` directions,
cosine-distributed about +Z) turned by its frame ``R_v``: +Z to the normal, then a twist
about it that hashes ``(seed, v)`` -- so a vertex's rays depend neither on how vertices are
chunked, nor on the thread count, nor on lmax. Origins sit ``offset * diag`` off the
surface along the normal (:func:`shvis.mesh.rays.surface_origins`). Arrays: points and
normals (N, 3) float64 in the mesh's frame; directions float32 unit vectors.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.bake.settings import BakeSettings
from shvis.mesh.rays import RayScene, bbox_diagonal, surface_origins
from shvis.sh.batch_rotation import zyz_matrices
from shvis.sh.sampling import sample_cosine_hemisphere

#: Rays one worker traces at a time (sets the vertex chunk size; 24 bytes of ray each).
CHUNK_RAYS = 1 << 18


def twist_angles(seed: int, vertices: np.ndarray) -> np.ndarray:
    """Angles in [0, 2 pi) per vertex id: splitmix64 of ``(seed, id)``, uniform, stateless."""
    with np.errstate(over="ignore"):
        z = np.asarray(vertices, dtype=np.uint64) + np.uint64(1)
        z = z * np.uint64(0x9E3779B97F4A7C15) + np.uint64(seed & 0xFFFFFFFF) * np.uint64(
            0xD1B54A32D192ED03
        )
        z ^= z >> np.uint64(30)
        z *= np.uint64(0xBF58476D1CE4E5B9)
        z ^= z >> np.uint64(27)
        z *= np.uint64(0x94D049BB133111EB)
        z ^= z >> np.uint64(31)
    return (z >> np.uint64(11)).astype(np.float64) * (2.0 * np.pi / 2.0**53)


def chunk_size(n_rays: int) -> int:
    """Vertices per work item: ``CHUNK_RAYS`` rays.

    Independent of lmax: a lower-lmax bake traces the very rays of a higher one.
    """
    return int(np.clip(CHUNK_RAYS // n_rays, 8, 8192))


def vertex_angles(
    normals: np.ndarray, seed: int, vertices: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ZYZ angles ``(alpha, beta, gamma)`` of the vertices' frames ``R_v``.

    ``R_v = Rz(alpha) Ry(beta) Rz(gamma)`` maps +Z to the normal (``alpha``, ``beta`` its
    azimuth and polar angle) and turns the pattern about it by ``gamma`` =
    :func:`twist_angles` ``(seed, v)``. At the poles ``alpha`` is arbitrary (0 when the
    normal has no xy part); the frame is still exact, being built from the angles.
    """
    n = np.asarray(normals, np.float64)
    alpha = np.arctan2(n[:, 1], n[:, 0])
    beta = np.arccos(np.clip(n[:, 2], -1.0, 1.0))
    return alpha, beta, twist_angles(seed, vertices)


@dataclass
class RayPlan:
    """The rays of a bake: the one place they are made (bake, GUI picking, benchmarks).

    Vertex ``v`` traces the cosine pattern of ``settings.scheme`` turned by its frame
    ``R_v`` (:func:`vertex_angles`: +Z to the normal, then a twist :func:`twist_angles`
    ``(seed, v)`` -- a hash of the vertex id, so the rays depend neither on how vertices
    are chunked, nor on the thread count, nor on lmax). Origins sit ``offset * diag`` off
    the surface along the normal.
    """

    points: np.ndarray  # (N, 3) float64
    normals: np.ndarray  # (N, 3) float64, unit (or zero: dead vertices)
    settings: BakeSettings
    #: The vertices traced (default: all), in this order; each gets the rays it gets in a
    #: bake of the whole mesh.
    ids: np.ndarray | None = None
    pattern: np.ndarray = field(init=False)  # (R, 3) float32, cosine-distributed about +Z
    chunk: int = field(init=False)
    diag: float = field(init=False)

    def __post_init__(self) -> None:
        pattern, _ = sample_cosine_hemisphere(
            self.settings.scheme, self.settings.rays, seed=self.settings.seed
        )
        self.pattern = pattern.astype(np.float32)
        if self.ids is None:
            self.ids = np.arange(len(self.points))
        self.chunk = chunk_size(len(pattern))
        self.diag = bbox_diagonal(self.points)

    @classmethod
    def of_mesh(cls, mesh: pv.PolyData, settings: BakeSettings) -> RayPlan:
        """The plan of ``mesh`` (points and point ``Normals``) under ``settings``."""
        return cls(
            np.asarray(mesh.points, dtype=np.float64),
            np.asarray(mesh.point_data["Normals"], dtype=np.float64),
            settings,
        )

    @property
    def n_rays(self) -> int:
        """Rays per vertex."""
        return len(self.pattern)

    def starts(self) -> list[int]:
        """Position (in ``ids``) of every chunk's first vertex."""
        return list(range(0, len(self.ids), self.chunk))

    def indices(self, start: int) -> np.ndarray:
        """Vertex ids of the chunk beginning at position ``start``."""
        return self.ids[start : start + self.chunk]

    def angles(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:func:`vertex_angles` of the vertices ``idx``."""
        return vertex_angles(self.normals[idx], self.settings.seed, idx)

    def rays(self, start: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Chunk ``start``'s ``(vertex ids (C,), origins (C, 3), dirs (C, R, 3))``, float32."""
        idx = self.indices(start)
        origins, dirs = self.turned(idx, zyz_matrices(*self.angles(idx)))
        return idx, origins, dirs

    def turned(self, idx: np.ndarray, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Origins (C, 3) and the pattern turned by ``frames`` (C, 3, 3) of ``idx``, float32.

        The directions ``w_k = R_v d_k`` come as a (C, R, 3) view of a component-major
        (3, C, R) block: one (3C x 3) . (3 x R) product fills it, and ``reshape(-1, 3)``
        stays a view (Embree's loop reads the strides as they are).
        """
        c = len(idx)
        rows = frames.astype(np.float32).transpose(1, 0, 2).reshape(3 * c, 3)
        dirs = (rows @ self.pattern.T).reshape(3, c, self.n_rays).transpose(1, 2, 0)
        origins = surface_origins(
            self.points[idx], self.normals[idx], self.settings.offset, self.diag
        ).astype(np.float32)
        return origins, dirs

    def ray_origins(self, origins: np.ndarray) -> np.ndarray:
        """Each of the chunk's origins (C, 3) once per ray: (C R, 3), laid out as the dirs."""
        block = np.empty((3, len(origins), self.n_rays), np.float32)
        block[:] = origins.T[:, :, None]
        return block.transpose(1, 2, 0).reshape(-1, 3)


def hemisphere_scene(points: np.ndarray, faces: np.ndarray) -> RayScene:
    """The Embree scene a traced bake casts its hemisphere rays into: robust mode off.

    A bake's rays leave points ``offset`` off the surface in directions turned by a hashed
    twist, so none is aimed at an edge or a vertex, and the fast mode answers them as the
    robust one (``shvis bench bake`` counts the rays that differ: none on 51M) about a
    fifth sooner. Whatever must reproduce a bake's rays (picking, Dask workers, the
    benchmark's bare baseline) builds its scene here.
    """
    return RayScene(points, faces, robust=False)


def vertex_rays(mesh: pv.PolyData, vertex: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rays a bake cast from one vertex, re-traced: ``(dirs, blocked, bent_normal)``.

    Uses the settings stored in the baked mesh's field data and its :class:`RayPlan`, so
    the directions are exactly those of the bake (for the GUI's picking).
    """
    baked = BakedMesh.from_polydata(mesh)
    settings = baked.settings
    if settings is None or not settings.traced:
        raise ValueError("this mesh was not baked with rays (unshadowed or no bake settings)")
    if not 0 <= vertex < mesh.n_points:
        raise ValueError(f"vertex {vertex} is not in [0, {mesh.n_points})")
    plan = RayPlan.of_mesh(mesh, settings)
    start = (vertex // plan.chunk) * plan.chunk
    idx, origins, dirs = plan.rays(start)
    k = vertex - start
    scene = hemisphere_scene(plan.points, np.asarray(mesh.regular_faces))
    try:
        blocked = scene.occluded(np.repeat(origins[k : k + 1], plan.n_rays, axis=0), dirs[k])
    finally:
        scene.close()
    return dirs[k].astype(np.float64), blocked, baked.bent_normal[vertex]
