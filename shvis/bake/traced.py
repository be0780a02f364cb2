"""The traced run of a bake: chunks of vertices on a thread pool, each one ray pass.

Both drivers call it -- :func:`shvis.bake.transfer.bake` (this process) and
:mod:`shvis.bake.distributed` (Dask workers, a vertex range each) -- and it imports
neither. Rays are cosine-distributed (density cos/pi, ``docs/conventions.md``); with
``V_k`` the visibility of ray ``w_k`` of ``N`` and ``n`` the vertex normal, the estimators
(``settings.estimator``) are

``"plain"``       ``T_i = (1/N) sum_k V_k Y_i(w_k)``, ``AO = (1/N) sum_k V_k``,
                  bent ~ ``sum_k V_k w_k``;
``"complement"``  the visibility's complement ``1 - V`` as a control variate: the exact
                  unshadowed result minus the plain estimate of what the blocked rays
                  remove, ``T_i = T_i^closed(n) - (1/N) sum_k (1 - V_k) Y_i(w_k)``,
                  ``AO = 1 - (1/N) sum_k (1 - V_k)``, bent ~
                  ``(2/3) n - (1/N) sum_k (1 - V_k) w_k`` (see :func:`_complement`).

The complement is unbiased wherever the plain one is (it is the plain estimator, applied
to the blocked part only), an unblocked vertex is exactly its closed form, and its AO
equals the plain AO (the cosine pattern integrates 1 exactly). Interreflection adds
``(albedo / N) sum_hits T^b(hit)`` per bounce to the direct transfer of either estimator.
Results are float32: transfer (V, (lmax+1)^2), AO (V,), bent normals (V, 3).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyvista as pv
from threadpoolctl import threadpool_limits

from shvis.bake.bake_arrays import BakeArrays
from shvis.bake.closed_form import unshadowed_transfer
from shvis.bake.ray_plan import RayPlan, hemisphere_scene
from shvis.bake.settings import BakeSettings, Estimator
from shvis.mesh.rays import RayScene
from shvis.sh import n_coeffs
from shvis.sh.basis import eval_basis
from shvis.sh.batch_rotation import rotate_zyz, zyz_matrices

ProgressFn = Callable[[int, int], None]
CancelFn = Callable[[], bool]


class BakeCancelled(Exception):
    """Raised by a bake when its ``cancel`` callback returned True."""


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
    :func:`shvis.accuracy.plan.plan` judges candidates on. ``scene`` reuses a built Embree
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
        transfer = unshadowed_transfer(normals[ids], settings.lmax)[0]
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

    # the basis once, on the local pattern, then a column of ones (the count of rays: AO)
    # and the pattern itself (for bent normals)
    pattern = plan.pattern.astype(np.float64)
    columns = [np.ones((n_rays, 1)), pattern]
    if want_basis:
        columns.insert(0, eval_basis(pattern, settings.lmax))
    # float64 although the transfer is stored in float32: a float32 product rounds
    # differently with the chunk size (BLAS blocking), and a bake must not depend on it
    local_table = np.ascontiguousarray(np.concatenate(columns, axis=1))  # (R, n + 4)
    complement = settings.estimator == Estimator.COMPLEMENT
    # plain: the sums of a vertex that no ray of which is blocked (most of a mesh's vertices)
    unblocked = None if complement else np.ones(n_rays) @ local_table

    def work(start: int) -> tuple[int, _Chunk]:
        idx = plan.indices(start)
        angles = plan.angles(idx)
        frames = zyz_matrices(*angles)  # R_v, once: rays, bent normals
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
        if complement:
            transfer, ao, bent = _complement(
                blocked, local_table, n, frames, angles, settings.lmax, want_basis
            )
        else:
            transfer, ao, bent = _plain(blocked, local_table, unblocked, frames, angles, want_basis)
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


Angles = tuple[np.ndarray, np.ndarray, np.ndarray]


def _plain(
    blocked: np.ndarray,
    local_table: np.ndarray,
    unblocked: np.ndarray,
    frames: np.ndarray,
    angles: Angles,
    want_basis: bool,
) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """The plain estimates of a chunk: the sums over its free rays.

    ``blocked`` (C, N) bool; ``local_table`` (N, n + 4) float64: each pattern ray's basis
    (if ``want_basis``), 1 and its direction, in the local frame; ``unblocked`` the table's
    column sums (a vertex without a blocked ray); ``frames`` (C, 3, 3) and ``angles`` (ZYZ,
    (C,) each) the vertices' frames ``R_v``. Returns transfer (C, n) float32 or None, AO
    (C,) float64 and the unnormalised bent normals ``sum_k V_k w_k`` (C, 3), world frame.
    """
    n_rays = blocked.shape[1]
    # (C, n + 4): sums in the local frame; only vertices with a blocked ray need the product
    local = np.repeat(unblocked[None, :], len(blocked), axis=0)
    shadowed = np.flatnonzero(blocked.any(axis=1))
    local[shadowed] = (~blocked[shadowed]).astype(np.float64) @ local_table
    ao = local[:, -4] / n_rays  # the column of ones: the count of free rays
    bent = np.einsum("cij,cj->ci", frames, local[:, -3:])
    transfer = None
    if want_basis:  # float32 as stored: half the memory of a 2M-vertex bake's parts
        transfer = (rotate_zyz(local[:, :-4], *angles) / n_rays).astype(np.float32)
    return transfer, ao, bent


def _complement(
    blocked: np.ndarray,
    local_table: np.ndarray,
    normals: np.ndarray,
    frames: np.ndarray,
    angles: Angles,
    lmax: int,
    want_basis: bool,
) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """The complement estimates of a chunk: the closed form less the blocked rays' sums.

    Arguments as :func:`_plain`'s, with the chunk's ``normals`` (C, 3) float64 (unit, or
    zero at dead vertices). With ``N`` rays of density ``cos / pi`` about ``n``:

    * transfer ``T_closed(n) - (1/N) sum_blocked Y(w_k)``, ``T_closed`` from
      :func:`~shvis.bake.closed_form.unshadowed_transfer` (float64, 0 at a zero normal);
    * AO ``1 - (1/N) sum_blocked 1``;
    * bent normal ``(2/3) n - (1/N) sum_blocked w_k`` (returned times ``N``, as the plain
      sum's scale): the unoccluded cosine-weighted mean direction is exact,
      ``(1/pi) int_H max(0, n . w) w dw = n (1/pi) int_0^{2 pi} int_0^{pi/2} cos^2 t sin t
      dt dphi = n (1/pi) (2 pi / 3) = (2/3) n``, per unit weight (AO = 1).

    Only vertices with a blocked ray take the product and the band rotation; the others
    are their closed form exactly. Returns transfer (C, n) float32 or None, AO (C,) and
    bent (C, 3) float64.
    """
    n_rays = blocked.shape[1]
    shadowed = np.flatnonzero(blocked.any(axis=1))
    removed = blocked[shadowed].astype(np.float64) @ local_table  # (S, n + 4), local frame
    ao = np.ones(len(blocked))
    ao[shadowed] -= removed[:, -4] / n_rays
    bent = (2.0 / 3.0 * n_rays) * normals
    bent[shadowed] -= np.einsum("cij,cj->ci", frames[shadowed], removed[:, -3:])
    transfer = None
    if want_basis:
        closed = unshadowed_transfer(normals, lmax)[0]
        turn = (a[shadowed] for a in angles)
        closed[shadowed] -= rotate_zyz(removed[:, :-4], *turn) / n_rays
        transfer = closed.astype(np.float32)
    return transfer, ao, bent


def _bounce(direct, faces, src, prim, u, v, n_rays, settings):
    """Add ``bounces`` diffuse interreflections from the stored front-face hits.

    ``T^{b+1} = T^0 + (albedo / N) sum_hits T^b(hit)``, ``T^0`` = ``direct``, the
    estimator's own direct transfer: the gathered term is a sum over blocked rays already
    (the plain estimate of what they bring back), so with the complement the whole is
    ``T_closed - (1/N) sum_blocked (Y(w_k) - albedo [front] T^b(hit_k))``.
    """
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
