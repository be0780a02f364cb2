"""Baking a mesh: :func:`bake` -- SH transfer, AO and bent normals (thesis 1.3.1, 2.3.2).

The local driver: the closed forms (:mod:`shvis.bake.closed_form`), the traced run
(:mod:`shvis.bake.traced`) on a thread pool, or that run on Dask workers
(:mod:`shvis.bake.distributed`) when given a client.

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
                  equals the sum over the turned rays to rounding (tested). That is the
                  ``"plain"`` estimator; the default ``"complement"`` one (``estimator``,
                  :mod:`shvis.bake.traced`) takes the closed form above and subtracts
                  the plain estimate of what the blocked rays remove -- the same rays, an
                  unblocked vertex exact.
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

from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh, mesh_hash
from shvis.bake.closed_form import closed_form_transfer, unshadowed_transfer
from shvis.bake.distributed import traced_on_dask
from shvis.bake.settings import BakeSettings
from shvis.bake.traced import CancelFn, ProgressFn, trace_transfer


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
    estimator: str = "complement",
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
        Triangles with point ``Normals`` (as :func:`shvis.mesh.load_mesh` returns).
    lmax, mode, rays, seed, scheme, offset, bounces, albedo, estimator
        See :class:`BakeSettings` and the module docstring.
    threads : int, optional
        Worker threads tracing vertex chunks (default: :func:`shvis.bake.traced.default_threads`).
    progress : callable(done, total), optional
        Called from the calling thread with vertices finished so far.
    cancel : callable() -> bool, optional
        Polled between chunks; when it returns True the bake stops with
        :class:`~shvis.bake.traced.BakeCancelled` and nothing is returned or written.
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
    pyvista.PolyData in the layout of :class:`~shvis.bake.baked.BakedMesh`: transfer
    (N, (lmax+1)^2), AO (N,) and bent normals (N, 3), float32, and the settings.
    """
    settings = BakeSettings(lmax, mode, rays, seed, scheme, offset, bounces, albedo, estimator)
    settings.validate(mesh.n_points)
    if "Normals" not in mesh.point_data:
        raise ValueError("mesh has no point 'Normals': load it with shvis.mesh.load_mesh")
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    faces = np.asarray(mesh.regular_faces, dtype=np.int64)
    if settings.mode == "unshadowed":
        transfer, ao, bent = unshadowed_transfer(normals, settings.lmax)
        if progress:
            progress(len(points), len(points))
    elif client is not None:
        transfer, ao, bent = traced_on_dask(
            client, mesh_hash(mesh), points, normals, faces, settings, progress, cancel, scratch
        )
    else:
        transfer, ao, bent = trace_transfer(
            points, normals, faces, settings, threads, progress, cancel, scratch=scratch
        )
    if settings.mode == "unshadowed+ao":
        transfer = closed_form_transfer(normals, settings.lmax, scratch)
    # a large bake (``scratch``) shares the input's points, faces and normals: no copy
    baked = BakedMesh.create(
        mesh, transfer, ao, bent, settings, source_hash=mesh_hash(mesh), deep=scratch is None
    )
    return baked.to_polydata()
