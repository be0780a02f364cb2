"""Per-vertex shadowed irradiance by Mitsuba 3: an independent path tracer as the judge.

``E(v) = int L(w) V_v(w) max(0, n_v . w) dw`` (the map's radiance units times steradians,
as :func:`shvis.accuracy.reference.reference_irradiance`), estimated the way Mitsuba's own
path tracer does its first bounce: per sample one direction drawn by the ``envmap``
emitter (Mitsuba's luminance-warped map sampling) and one drawn cosine-weighted about the
normal (Mitsuba's ``warp.square_to_cosine_hemisphere``), combined with the balance
heuristic (multiple importance sampling), each traced by Mitsuba's ray tracer against the
mesh (``spp`` samples = ``2 spp`` rays per vertex). Nothing of shvis's sampling, tracing or
map lookup is used: only the problem's definition -- the mesh, its vertex normals, the map
and the rays' start ``offset x bbox diagonal`` off the surface along the normal.

The map is handed over as Mitsuba's lat-long bitmap with ``to_world`` = the map's
orientation (the two lat-long conventions are the same: ``+y`` at the top row, ``u = 0``
towards ``-z``, ``u = 1/4`` towards ``+x``), each texel repeated
:data:`UPSAMPLE` x :data:`UPSAMPLE` times, so that Mitsuba's bilinear filtering sees the
piecewise-constant map shvis integrates except at texel edges.

Mitsuba is an optional extra (``pip install shvis[versus]``); its LLVM back end needs
Debian's ``libllvm19``. :func:`require_mitsuba` says so when either is missing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.lighting.environment import Environment
from shvis.mesh.rays import bbox_diagonal, surface_origins

#: Mitsuba's CPU variant (LLVM JIT, RGB).
VARIANT = "llvm_ad_rgb"
#: Each texel of the map repeated this many times along each axis for Mitsuba's bitmap.
UPSAMPLE = 2
#: Samples (vertex x spp lanes) traced in one Dr.Jit kernel launch (bounds memory).
LANES_PER_LAUNCH = 1 << 21


class MitsubaMissing(RuntimeError):
    """Mitsuba 3 or its LLVM back end is not installed; the message says how to install."""


def require_mitsuba():
    """Import Mitsuba with its CPU variant set; :class:`MitsubaMissing` if it cannot run."""
    try:
        import mitsuba as mi
    except ImportError as exc:
        raise MitsubaMissing(
            "the Mitsuba comparison needs Mitsuba 3: pip install 'shvis[versus]' "
            f"(and Debian's libllvm19 for its CPU back end) [{exc}]"
        ) from None
    try:
        mi.set_variant(VARIANT)
    except (ImportError, AttributeError, RuntimeError) as exc:
        raise MitsubaMissing(
            f"Mitsuba 3 cannot start its {VARIANT} variant: install Debian's libllvm19 "
            f"(apt-get install libllvm19) [{exc}]"
        ) from None
    return mi


@dataclass(frozen=True)
class MitsubaIrradiance:
    """Mitsuba's per-vertex irradiance (V, 3) at ``vertices``, ``spp`` samples each.

    ``seconds``: the wall time of the solve (the Mitsuba scene's build included).
    """

    vertices: np.ndarray
    irradiance: np.ndarray
    spp: int
    seconds: float


def _scene(mi, mesh: pv.PolyData, env: Environment):
    """A Mitsuba scene of the mesh (no BSDF needed: only its rays are traced) and the map."""
    import drjit as dr

    latlong = env if env.kind == "latlong" else env.to_latlong()
    image = np.repeat(np.repeat(np.asarray(latlong.data, np.float32), UPSAMPLE, 0), UPSAMPLE, 1)
    to_world = np.eye(4)
    to_world[:3, :3] = latlong.orientation
    points = np.asarray(mesh.points, dtype=np.float32)
    faces = np.asarray(mesh.regular_faces, dtype=np.uint32)
    shape = mi.Mesh("shvis", len(points), len(faces), has_vertex_normals=False)
    params = mi.traverse(shape)
    params["vertex_positions"] = dr.ravel(mi.Point3f(points.T))
    params["faces"] = dr.ravel(mi.Vector3u(faces.T))
    params.update()
    return mi.load_dict(
        {
            "type": "scene",
            "mesh": shape,
            "sky": {
                "type": "envmap",
                "bitmap": mi.Bitmap(np.ascontiguousarray(image)),
                "to_world": mi.ScalarTransform4f(to_world.tolist()),
            },
        }
    )


def _launch(mi, scene, origins: np.ndarray, normals: np.ndarray, spp: int, seed: int):
    """Summed MIS terms (V, 3) of ``spp`` samples at each of ``origins`` (one kernel)."""
    import drjit as dr

    n = len(origins) * spp
    o = mi.Point3f(np.repeat(origins, spp, axis=0).astype(np.float32).T)
    nrm = mi.Vector3f(np.repeat(normals, spp, axis=0).astype(np.float32).T)
    rng = mi.PCG32(size=n, initstate=seed)
    emitter = scene.environment()

    # the map's own sample, with the cosine density it could also have come from
    it = dr.zeros(mi.Interaction3f, n)
    it.p = o
    sample = mi.Point2f(rng.next_float32(), rng.next_float32())
    ds, weight = emitter.sample_direction(it, sample)  # weight = L / p_map
    cos_map = dr.dot(nrm, ds.d)
    up = cos_map > 0
    blocked = scene.ray_test(mi.Ray3f(o, ds.d), up)
    p_cos = dr.maximum(cos_map, 0) * dr.inv_pi
    mis = ds.pdf / (ds.pdf + p_cos)
    term_map = dr.select(up & ~blocked, weight * cos_map * mis, 0)

    # the cosine sample, with the map's density of its direction
    frame = mi.Frame3f(nrm)
    d = frame.to_world(mi.warp.square_to_cosine_hemisphere(
        mi.Point2f(rng.next_float32(), rng.next_float32())))  # fmt: skip
    cos_d = dr.maximum(dr.dot(nrm, d), 1e-12)
    free = ~scene.ray_test(mi.Ray3f(o, d))
    si = dr.zeros(mi.SurfaceInteraction3f, n)
    si.wi = -d
    radiance = emitter.eval(si, free)
    dsc = dr.zeros(mi.DirectionSample3f, n)
    dsc.d = d
    p_map = emitter.pdf_direction(it, dsc, free)
    term_cos = dr.select(free, radiance * cos_d / (cos_d * dr.inv_pi + p_map), 0)

    total = np.array(term_map + term_cos, dtype=np.float64).T  # (n, 3)
    return total.reshape(len(origins), spp, 3).sum(axis=1)


def mitsuba_irradiance(
    mesh: pv.PolyData,
    env: Environment,
    spp: int,
    seed: int = 0,
    *,
    vertices: np.ndarray | None = None,
    offset: float = 1e-4,
) -> MitsubaIrradiance:
    """Shadowed irradiance (V, 3) at ``vertices`` (default all) by Mitsuba 3 (module docstring).

    ``spp`` samples per vertex (each a map sample and a cosine sample: ``2 spp`` rays);
    ``seed`` seeds Mitsuba's PCG32 streams (one per launch). ``seconds`` covers the whole
    solve: the Mitsuba scene's build, every launch and the copy back.
    """
    if spp < 1:
        raise ValueError(f"spp must be >= 1, got {spp}")
    if "Normals" not in mesh.point_data:
        raise ValueError("mesh has no point 'Normals': load it with shvis.mesh.load_mesh")
    mi = require_mitsuba()
    t0 = time.perf_counter()
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    ids = np.arange(mesh.n_points) if vertices is None else np.asarray(vertices, np.int64)
    origins = surface_origins(points[ids], normals[ids], offset, bbox_diagonal(points))
    scene = _scene(mi, mesh, env)
    step = max(1, LANES_PER_LAUNCH // spp)
    sums = np.zeros((len(ids), 3))
    for k, start in enumerate(range(0, len(ids), step)):
        chunk = slice(start, start + step)
        sums[chunk] = _launch(mi, scene, origins[chunk], normals[ids[chunk]], spp, seed + k)
    return MitsubaIrradiance(ids, sums / spp, spp, time.perf_counter() - t0)
