"""Baking past one process: vertex ranges as Dask tasks, the same result as a local bake.

:func:`traced_on_dask` splits the vertices into ranges of whole bake chunks
(:func:`shvis.bake.transfer.chunk_size` vertices each, ``chunks_per_task`` of them), so a
task traces exactly the chunks -- same vertices, same rays (the frames hash the vertex id),
same array shapes, BLAS on one thread -- that :func:`shvis.bake.bake` traces locally: the
result is equal **bit for bit**, whatever the worker count or the order tasks finish in.
The mesh is scattered to every worker once; each worker process keeps the Embree scene of
the last mesh it saw. Tasks are pure functions of their inputs, so a task lost with a
killed worker is simply run again (``retries``) and gives the same rows. Results stream
back into preallocated arrays as tasks finish (``progress`` counts vertices); ``cancel``
stops the bake with :class:`~shvis.bake.transfer.BakeCancelled` and nothing is returned,
so :func:`shvis.bake.bake_cached` writes no file.

Interreflected bakes need every vertex's hits at once and are refused.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import uuid
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from shvis.bake.bake_arrays import BakeArrays
from shvis.bake.ray_plan import chunk_size, hemisphere_scene
from shvis.bake.settings import BakeSettings
from shvis.bake.traced import BakeCancelled, CancelFn, ProgressFn, trace_transfer
from shvis.mesh.rays import RayScene
from shvis.sh import n_coeffs

#: Bake chunks per Dask task (a task of 256-ray vertices: 16 x 1024 vertices).
CHUNKS_PER_TASK = 16
#: Times a task lost with its worker is run again.
RETRIES = 3

_worker_scene: dict[str, RayScene] = {}
_worker_lock = threading.Lock()


def _scene_for(key: str, points: np.ndarray, faces: np.ndarray) -> RayScene:
    """The Embree scene of mesh ``key`` in this worker process (the last mesh is kept)."""
    with _worker_lock:
        if key not in _worker_scene:
            for old in _worker_scene.values():
                old.close()
            _worker_scene.clear()
            _worker_scene[key] = hemisphere_scene(points, faces)
        return _worker_scene[key]


def bake_range(
    key: str,
    points: np.ndarray,
    normals: np.ndarray,
    faces: np.ndarray,
    settings: BakeSettings,
    start: int,
    stop: int,
) -> tuple[int, np.ndarray | None, np.ndarray, np.ndarray]:
    """One task: ``(start, transfer, ao, bent)`` of vertices ``start .. stop - 1``."""
    scene = _scene_for(key, points, faces)
    ids = np.arange(start, stop)
    transfer, ao, bent = trace_transfer(points, normals, faces, settings, 1, None, None, ids, scene)
    return start, transfer, ao, bent


def task_ranges(n_vertices: int, n_rays: int, chunks_per_task: int):
    """``(start, stop)`` of every task: whole local chunks, the last one shorter."""
    step = chunk_size(n_rays) * chunks_per_task
    return [(s, min(s + step, n_vertices)) for s in range(0, n_vertices, step)]


def traced_on_dask(
    client,
    key: str,
    points: np.ndarray,
    normals: np.ndarray,
    faces: np.ndarray,
    settings: BakeSettings,
    progress: ProgressFn | None = None,
    cancel: CancelFn | None = None,
    scratch: Path | str | None = None,
    chunks_per_task: int | None = None,
) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """Transfer, AO and bent normals (float32) of a traced bake run on a ``distributed.Client``.

    ``key`` names the mesh (:func:`shvis.bake.transfer.mesh_hash`) for the workers' scene
    cache. Equal to the local bake bit for bit (module docstring). Each task's rows are
    written into :class:`~shvis.bake.bake_arrays.BakeArrays` as it finishes (memory-mapped
    in ``scratch`` if given). ``chunks_per_task`` defaults to :data:`CHUNKS_PER_TASK`.
    """
    chunks_per_task = chunks_per_task or CHUNKS_PER_TASK
    from distributed import as_completed

    if settings.mode == "interreflected":
        raise ValueError("interreflected bakes need every vertex at once: bake them locally")
    n = len(points)
    # keys of this call alone: content-hashed scatter keys and task keys named after the
    # mesh were shared by the next bake of the same mesh, which the release and the
    # cancelling of this one's then took away from it ("lost dependencies", or a hang)
    call = uuid.uuid4().hex[:12]
    shared = client.scatter([points, normals, faces], broadcast=True, hash=False)
    futures = [
        client.submit(
            bake_range,
            key,
            *shared,
            settings,
            start,
            stop,
            key=f"shvis-bake-{key[:16]}-{call}-{start}",
            retries=RETRIES,
            pure=False,
        )
        for start, stop in task_ranges(n, settings.rays, chunks_per_task)
    ]
    want_basis = settings.mode != "unshadowed+ao"
    out = BakeArrays.allocate(n, n_coeffs(settings.lmax) if want_basis else None, scratch)
    done = 0
    try:
        for future in as_completed(futures):
            if cancel is not None and cancel():
                raise BakeCancelled("bake cancelled")
            start, t, a, b = future.result()
            out.write(slice(start, start + len(a)), t, a, b)
            done += len(a)
            future.release()
            if progress is not None:
                progress(done, n)
    finally:
        client.cancel(futures)
    return out.transfer, out.ao, out.bent


@contextlib.contextmanager
def local_client(workers: int) -> Iterator:
    """A ``distributed.Client`` of a fresh LocalCluster: ``workers`` one-thread processes."""
    from distributed import Client, LocalCluster

    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
