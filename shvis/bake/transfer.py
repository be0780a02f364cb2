"""Per-vertex SH transfer, ambient occlusion and bent normals (thesis 1.3.1, 2.3.2).

Conventions (``docs/conventions.md``), with ``V`` the visibility and ``n`` the vertex normal:

* ``T_i = (1/pi) int V(w) max(0, n . w) Y_i(w) dw`` -- exitant radiance of albedo ``rho``
  under light ``L`` is ``rho sum_i L_i T_i``;
* ``AO = (1/pi) int V(w) max(0, n . w) dw`` (1 = unoccluded; ``AO = sqrt(4 pi) T_0``);
* bent normal = normalised cosine-weighted mean of the unoccluded directions.

Modes:

``"unshadowed"``  closed form, no rays: ``T = rotate_zonal(clamped_cosine_zh) / pi`` at n.
``"unshadowed+ao"`` that closed form, and AO and bent normals from the rays below (no
                  basis evaluated per ray): the thesis' unshadowed SH times AO.
``"shadowed"``    cosine-distributed rays (stratified or spherical-Fibonacci pattern,
                  turned by a random angle about each normal); with density ``cos / pi``
                  the estimators are ``T_i = (1/N) sum_k V_k Y_i(w_k)``,
                  ``AO = (1/N) sum_k V_k``, bent ~ ``sum_k V_k w_k`` -- one ray pass gives
                  all three. Every vertex traces the same local pattern ``d_k`` turned by
                  its frame ``R_v`` (``w_k = R_v d_k``), so the basis is evaluated once, on
                  the pattern: ``T(v) = D(R_v) t(v)`` with ``t(v) = (1/N) sum_k V_k Y(d_k)``
                  -- one (vertices x N) . (N x n) product per chunk, then each vertex's
                  band rotation (:func:`shvis.sh.batch_rotation.rotate_zyz`). Exact: it
                  equals the sum over the turned rays to rounding (tested).
``"interreflected"`` the shadowed pass with first-hit queries; every occluded ray that hits
                  the front of a face brings the transfer of the hit point (barycentric
                  mix of its triangle's vertices) times ``albedo`` (Sloan et al. 2002):
                  ``T^{b+1} = T^0 + (albedo / N) sum_hits T^b(hit)``. Front and back are
                  judged by the interpolated vertex normals at the hit, not the winding;
                  hits on the back (inside a closed object, under an open sheet) bring 0.

Rays start at ``p + offset * diag * n`` (``diag``: the bounding-box diagonal), which keeps
them off their own faces; Embree tests both sides of every triangle, so an open mesh's
back faces occlude. Vertices with a zero normal get zero transfer and AO.
"""

from __future__ import annotations

import hashlib
import os
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pyvista as pv
from threadpoolctl import threadpool_limits

from shvis.bake.bake_arrays import BakeArrays, result_array
from shvis.bake.embree import RayScene
from shvis.bake.settings import BakeSettings, settings_of
from shvis.sh import n_coeffs
from shvis.sh.basis import eval_basis
from shvis.sh.batch_rotation import rotate_zyz, zyz_matrices
from shvis.sh.sampling import sample_cosine_hemisphere
from shvis.sh.zonal import clamped_cosine_zh, rotate_zonal

#: Rays one worker traces at a time (sets the vertex chunk size; 24 bytes of ray each).
CHUNK_RAYS = 1 << 18

ProgressFn = Callable[[int, int], None]
CancelFn = Callable[[], bool]


class BakeCancelled(Exception):
    """Raised by :func:`bake` when its ``cancel`` callback returned True."""


def mesh_hash(mesh: pv.PolyData) -> str:
    """SHA-256 of the points, faces and normals: what a cached bake depends on."""
    h = hashlib.sha256()
    for part, dtype in (
        (mesh.points, np.float64),
        (mesh.regular_faces, np.int64),
        (mesh.point_data["Normals"], np.float64),
    ):
        h.update(memoryview(np.ascontiguousarray(part, dtype=dtype)).cast("B"))  # no copy
    return h.hexdigest()


def bake(
    mesh: pv.PolyData,
    lmax: int = 4,
    mode: str = "shadowed",
    rays: int = 256,
    seed: int = 0,
    *,
    scheme: str = "fibonacci",
    offset: float = 1e-4,
    bounces: int = 1,
    albedo: float = 0.8,
    threads: int | None = None,
    progress: ProgressFn | None = None,
    cancel: CancelFn | None = None,
    client=None,
    scratch: Path | str | None = None,
) -> pv.PolyData:
    """Bake transfer, AO and bent normals; returns a copy of ``mesh`` carrying them.

    Parameters
    ----------
    mesh : pyvista.PolyData
        Triangles with point ``Normals`` (as :func:`shvis.bake.load_mesh` returns).
    lmax, mode, rays, seed, scheme, offset, bounces, albedo
        See :class:`BakeSettings` and the module docstring.
    threads : int, optional
        Worker threads tracing vertex chunks (default: :func:`default_threads`).
    progress : callable(done, total), optional
        Called from the calling thread with vertices finished so far.
    cancel : callable() -> bool, optional
        Polled between chunks; when it returns True the bake stops with
        :class:`BakeCancelled` and nothing is returned or written.
    client : distributed.Client, optional
        Trace on this Dask cluster instead (:mod:`shvis.bake.distributed`): the same result
        bit for bit; ``threads`` is then each worker's business.
    scratch : path, optional
        A directory for the results as memory-mapped ``.npy`` files
        (:mod:`shvis.bake.bake_arrays`); the returned mesh's arrays are views of them, so
        keep the directory until the mesh is saved, and it shares ``mesh``'s points, faces
        and normals rather than copying them. For meshes whose results should not sit in
        memory (10M vertices: 1 GB of lmax-4 transfer, 1 GB of mesh).

    Returns
    -------
    pyvista.PolyData with point data ``sh_transfer`` (N, (lmax+1)^2) float32, ``ao`` (N,)
    float32, ``bent_normal`` (N, 3) float32 and field data ``bake_*`` describing the bake.
    """
    settings = BakeSettings(lmax, mode, rays, seed, scheme, offset, bounces, albedo)
    settings.validate(mesh.n_points)
    if "Normals" not in mesh.point_data:
        raise ValueError("mesh has no point 'Normals': load it with shvis.bake.load_mesh")
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    faces = np.asarray(mesh.regular_faces, dtype=np.int64)
    if settings.mode == "unshadowed":
        transfer, ao, bent = _unshadowed(normals, settings.lmax)
        if progress:
            progress(len(points), len(points))
    elif client is not None:
        from shvis.bake.distributed import traced_on_dask  # it imports this module

        transfer, ao, bent = traced_on_dask(
            client, mesh_hash(mesh), points, normals, faces, settings, progress, cancel, scratch
        )
    else:
        transfer, ao, bent = trace_transfer(
            points, normals, faces, settings, threads, progress, cancel, scratch=scratch
        )
    if settings.mode == "unshadowed+ao":
        transfer = _closed_form_transfer(normals, settings.lmax, scratch)
    # a large bake (``scratch``) shares the input's points, faces and normals: no copy
    out = mesh.copy(deep=scratch is None)
    # float32 arrays (memory-mapped ones too) go to VTK as they are: no copy
    out.point_data["sh_transfer"] = np.asarray(transfer, np.float32)
    out.point_data["ao"] = np.asarray(ao, np.float32)
    out.point_data["bent_normal"] = np.asarray(bent, np.float32)
    for key, value in asdict(settings).items():
        out.field_data[f"bake_{key}"] = [value]
    out.field_data["bake_source_hash"] = [mesh_hash(mesh)]
    return out


def _unshadowed(normals: np.ndarray, lmax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    valid = np.linalg.norm(normals, axis=1) > 0.5
    transfer = np.zeros((len(normals), n_coeffs(lmax)))
    if valid.any():
        transfer[valid] = rotate_zonal(clamped_cosine_zh(lmax), normals[valid]) / np.pi
    return transfer, valid.astype(float), np.where(valid[:, None], normals, 0.0)


def _closed_form_transfer(
    normals: np.ndarray, lmax: int, scratch: Path | str | None, rows: int = 1 << 18
) -> np.ndarray:
    """The unshadowed transfer at every normal, float32, built ``rows`` vertices at a time."""
    out = result_array("sh_transfer", (len(normals), n_coeffs(lmax)), scratch)
    for start in range(0, len(normals), rows):
        out[start : start + rows] = _unshadowed(normals[start : start + rows], lmax)[0]
    return out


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
        ptp = self.points.max(axis=0) - self.points.min(axis=0) if len(self.points) else 0.0
        self.diag = float(np.linalg.norm(ptp)) or 1.0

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
        n = self.normals[idx]
        origins = (self.points[idx] + self.settings.offset * self.diag * n).astype(np.float32)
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
    settings = settings_of(mesh)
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
    return dirs[k].astype(np.float64), blocked, np.asarray(mesh.point_data["bent_normal"][vertex])


@dataclass
class _Chunk:
    transfer: np.ndarray | None
    ao: np.ndarray
    bent: np.ndarray
    hits: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None


def bake_vertices(
    mesh: pv.PolyData,
    settings: BakeSettings,
    vertices: np.ndarray,
    *,
    scene: RayScene | None = None,
    threads: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transfer (V, n), AO (V,) and bent normals (V, 3) of a traced bake at ``vertices`` only.

    Each vertex traces exactly the rays of a bake of the whole mesh (the frames hash the
    vertex id), so the rows equal :func:`bake`'s at those vertices -- what
    :func:`shvis.bake.plan.plan` judges candidates on. ``scene`` reuses a built Embree
    scene of ``mesh``: :func:`hemisphere_scene`, as the bake's, for the very rows; a robust
    one answers the hemisphere rays alike (the plan's lights need one). Interreflection
    needs every vertex and is refused.
    """
    settings.validate()
    if settings.mode not in ("shadowed", "unshadowed+ao"):
        raise ValueError(
            f"bake_vertices traces shadowed or unshadowed+ao bakes, not {settings.mode!r}"
        )
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    faces = np.asarray(mesh.regular_faces, dtype=np.int64)
    ids = np.asarray(vertices, dtype=np.int64)
    transfer, ao, bent = trace_transfer(
        points, normals, faces, settings, threads, None, None, ids=ids, scene=scene
    )
    if settings.mode == "unshadowed+ao":
        transfer = _unshadowed(normals[ids], settings.lmax)[0]
    return transfer, ao, bent


def trace_transfer(
    points,
    normals,
    faces,
    settings: BakeSettings,
    threads,
    progress,
    cancel,
    ids=None,
    scene=None,
    scratch: Path | str | None = None,
):
    """Transfer (V, n) or None, AO (V,), bent normals (V, 3) of vertices ``ids`` (all).

    The traced bake's work: chunks of :func:`chunk_size` vertices on ``threads`` workers,
    each written into :class:`~shvis.bake.bake_arrays.BakeArrays` as it finishes (float32;
    memory-mapped files in ``scratch`` if given).
    """
    own_scene = scene is None
    scene = hemisphere_scene(points, faces) if own_scene else scene
    plan = RayPlan(points, normals, settings, ids)
    n_rays = plan.n_rays
    starts = plan.starts()
    want_hits = settings.mode == "interreflected"
    want_basis = settings.mode != "unshadowed+ao"

    # the basis once, on the local pattern, then a column of ones (the count of free rays:
    # AO) and the pattern itself (for bent normals)
    pattern = plan.pattern.astype(np.float64)
    columns = [np.ones((n_rays, 1)), pattern]
    if want_basis:
        columns.insert(0, eval_basis(pattern, settings.lmax))
    # float64 although the transfer is stored in float32: a float32 product rounds
    # differently with the chunk size (BLAS blocking), and a bake must not depend on it
    local_table = np.ascontiguousarray(np.concatenate(columns, axis=1))  # (R, n + 4)
    # the sums of a vertex that no ray of which is blocked (most of a mesh's vertices)
    unblocked = np.ones(n_rays) @ local_table

    def work(start: int) -> tuple[int, _Chunk]:
        idx = plan.indices(start)
        alpha, beta, gamma = plan.angles(idx)
        frames = zyz_matrices(alpha, beta, gamma)  # R_v, once: rays, bent normals
        start_at, dirs = plan.turned(idx, frames)
        n = normals[idx]
        flat = dirs.reshape(-1, 3)
        origins = plan.ray_origins(start_at)
        hits = None
        if want_hits:
            res = scene.intersect(origins, flat)
            prim = np.asarray(res["primID"])
            blocked = prim != -1
            which = np.flatnonzero(blocked)
            u, v = np.asarray(res["u"])[which], np.asarray(res["v"])[which]
            tri = faces[prim[which]]
            n_hit = (
                (1 - u - v)[:, None] * normals[tri[:, 0]]
                + u[:, None] * normals[tri[:, 1]]
                + v[:, None] * normals[tri[:, 2]]
            )
            front = np.einsum("ij,ij->i", n_hit, flat[which]) < 0  # the lit side only
            which, u, v = which[front], u[front], v[front]
            hits = (idx[which // n_rays], prim[which], u, v)
        else:
            blocked = scene.occluded(origins, flat)
        blocked = blocked.reshape(len(idx), n_rays)
        # (C, n + 4): sums in the local frame; only vertices with a blocked ray need the product
        local = np.repeat(unblocked[None, :], len(idx), axis=0)
        shadowed = np.flatnonzero(blocked.any(axis=1))
        local[shadowed] = (~blocked[shadowed]).astype(np.float64) @ local_table
        ao = local[:, -4] / n_rays  # the column of ones: the count of free rays
        bent = np.einsum("cij,cj->ci", frames, local[:, -3:])
        transfer = None
        if want_basis:  # float32 as stored: half the memory of a 2M-vertex bake's parts
            transfer = (rotate_zyz(local[:, :-4], alpha, beta, gamma) / n_rays).astype(np.float32)
        norm = np.linalg.norm(bent, axis=1)
        bent = np.where(norm[:, None] > 1e-12, bent / np.maximum(norm, 1e-300)[:, None], n)
        dead = np.linalg.norm(n, axis=1) < 0.5
        if transfer is not None:
            transfer[dead] = 0.0
        ao[dead], bent[dead] = 0.0, 0.0
        return start, _Chunk(transfer, ao, bent, hits)

    out = BakeArrays.allocate(
        len(plan.ids), n_coeffs(settings.lmax) if want_basis else None, scratch
    )
    hit_parts: dict[int, tuple] = {}

    def store(start: int, part: _Chunk) -> None:
        out.write(slice(start, start + len(part.ao)), part.transfer, part.ao, part.bent)
        if want_hits:
            hit_parts[start] = part.hits

    try:
        # the workers are the parallelism: BLAS threads of their own would spin on the cores
        # Embree traces on (process-wide while the bake runs)
        with threadpool_limits(1, user_api="blas"):
            _run_chunks(work, starts, threads, len(plan.ids), progress, cancel, store)
    finally:
        if own_scene:
            scene.close()  # now, in this thread -- not whenever a traceback lets go of it
    if want_hits:
        src, prim, u, v = (np.concatenate([hit_parts[s][k] for s in starts]) for k in range(4))
        out.transfer[:] = _bounce(
            np.asarray(out.transfer), faces, src, prim, u, v, n_rays, settings
        )
    return out.transfer, out.ao, out.bent


def _bounce(direct, faces, src, prim, u, v, n_rays, settings):
    """Add ``bounces`` diffuse interreflections from the stored front-face hits."""
    tri = faces[prim]
    w = np.stack([1.0 - u - v, u, v], axis=1)
    current = direct
    for _ in range(settings.bounces):
        at_hit = (
            w[:, 0:1] * current[tri[:, 0]]
            + w[:, 1:2] * current[tri[:, 1]]
            + w[:, 2:3] * current[tri[:, 2]]
        )
        gathered = np.zeros_like(direct)
        np.add.at(gathered, src, at_hit)
        current = direct + settings.albedo * gathered / n_rays
    return current


def default_threads() -> int:
    """Bake workers unless told otherwise: one per core.

    Embree and numpy release the GIL, so the workers overlap one chunk's numpy work with
    another's tracing; measured on 2 cores (``shvis bench bake``), a second worker per core
    only adds contention once BLAS is held to one thread.
    """
    return os.cpu_count() or 1


def _run_chunks(work, starts, threads, total, progress, cancel, store) -> None:
    """Run ``work(start)`` for every chunk on a pool, ``store`` each result as it comes.

    Polls ``cancel``; reports progress. ``store`` runs in the calling thread.
    """
    workers = max(1, threads or default_threads())
    stop = threading.Event()
    pending: set[Future] = set()
    queue = list(reversed(starts))
    done = 0
    with ThreadPoolExecutor(workers) as pool:
        try:
            while queue or pending:
                if cancel is not None and cancel():
                    stop.set()
                    raise BakeCancelled("bake cancelled")
                while queue and len(pending) < 2 * workers:
                    pending.add(pool.submit(work, queue.pop()))
                finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for fut in finished:
                    start, part = fut.result()
                    store(start, part)
                    done += len(part.ao)
                    if progress is not None:
                        progress(done, total)
        finally:
            for fut in pending:
                fut.cancel()
