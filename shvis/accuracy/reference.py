"""Shadowed irradiance per vertex by ray-traced Monte Carlo: the reference that uses no SH.

``E(v) = int L(w) V_v(w) max(0, n_v . w) dw`` (the map's radiance units times
steradians), estimated per vertex by multiple importance sampling with the balance
heuristic (Veach 1997, 9.2): ``rays / 2`` samples from each of

* ``p_cos = max(0, n . w) / pi`` (cosine about the normal), good for broad skies;
* ``p_map`` picks a texel with probability proportional to its luminance (Rec. 709) times
  its solid angle, then a direction uniformly inside it (texels are rows of equal
  ``cos theta`` steps and columns of equal ``phi`` steps, so uniform in ``(cos theta,
  phi)`` is uniform in solid angle): ``p_map = P(texel) / Omega(texel)``, good for suns.

and ``E = mean_cos(t) + mean_map(t)`` with ``t = L V cos / (p_cos + p_map)``. The standard
error is ``sqrt(s_cos^2 + s_map^2) / sqrt(rays / 2)`` from the two sample variances.
The map is the piecewise-constant function of its texels (no filtering), so a lat-long
map's own every-texel sum is exactly what this converges to. Visibility rays start
``offset x bbox diagonal`` off the surface along the normal, as the bake's do; Embree
tests both faces.

:func:`placed_references` traces several meshes set in one world (a :class:`Placement`
each: turned, then moved), each alone in its own frame, with one progress count.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.bake.traced import BakeCancelled, CancelFn, ProgressFn, default_threads
from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_row_solid_angles, latlong_theta_edges
from shvis.lighting.local import NearLight
from shvis.lighting.tonemap import REC709
from shvis.mesh.rays import RayScene, bbox_diagonal, surface_origins
from shvis.sh.batch_rotation import zyz_matrices

#: Vertices whose samples are drawn and traced at once (bounds memory: 24 B per ray).
VERTICES_PER_CHUNK = 256


@dataclass(frozen=True)
class ReferenceIrradiance:
    """Per-vertex Monte Carlo irradiance: ``irradiance`` and ``stderr`` (V, 3) at ``vertices``.

    ``rays``: the samples every vertex has; ``vertex_rays`` (V,), when refined
    (:func:`shvis.accuracy.refine.refine_reference`): each vertex's own count, ``>= rays``.
    """

    vertices: np.ndarray
    irradiance: np.ndarray
    stderr: np.ndarray
    rays: int
    vertex_rays: np.ndarray | None = None

    def ray_counts(self) -> np.ndarray:
        """Samples per vertex (V,) int."""
        if self.vertex_rays is None:
            return np.full(len(self.vertices), self.rays, dtype=np.int64)
        return np.asarray(self.vertex_rays, dtype=np.int64)

    def describe(self) -> str:
        """``512-ray``, or ``512-4096-ray`` once refined to different counts."""
        counts = self.ray_counts()
        low, high = (int(counts.min()), int(counts.max())) if len(counts) else (self.rays,) * 2
        return f"{low}-ray" if low == high else f"{low}-{high}-ray"


@dataclass(frozen=True, eq=False)
class Placement:
    """A mesh set in the world: object -> world ``rotation`` (3, 3), then ``translation`` (3,)."""

    mesh: pv.PolyData
    rotation: np.ndarray
    translation: np.ndarray

    def environment(self, env: Environment) -> Environment:
        """A world-frame environment as the mesh's frame sees it (distant: rotation only)."""
        return env.rotated(self.rotation.T)

    def near_lights(self, lights: Sequence[NearLight]) -> list[NearLight]:
        """World-frame near lights moved into the mesh's frame."""
        to_mesh = self.rotation.T
        return [light.transformed(to_mesh, -to_mesh @ self.translation) for light in lights]


class _MapSampler:
    """Luminance x solid-angle sampling of a lat-long map's texels (world directions)."""

    def __init__(self, env: Environment) -> None:
        latlong = env if env.kind == "latlong" else env.to_latlong()
        self.data = np.asarray(latlong.data, dtype=np.float64)
        self.orientation = np.asarray(latlong.orientation, dtype=np.float64)
        self.h, self.w = self.data.shape[:2]
        self.cos_edges = np.cos(latlong_theta_edges(self.h))
        omega = np.repeat(latlong_row_solid_angles(self.h, self.w), self.w)
        power = np.maximum(self.data.reshape(-1, 3) @ REC709, 0.0) * omega
        total = power.sum()
        # a black map: fall back to solid-angle sampling (the estimate is 0 either way)
        self.p_texel = power / total if total > 0 else omega / omega.sum()
        self.cdf = np.cumsum(self.p_texel)
        self.cdf[-1] = 1.0
        self.pdf_texel = self.p_texel / omega  # density per steradian inside each texel

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` world directions drawn from ``p_map``."""
        texel = np.minimum(
            np.searchsorted(self.cdf, rng.random(n), side="right"), self.cdf.size - 1
        )
        row, col = np.divmod(texel, self.w)
        a, b = self.cos_edges[row], self.cos_edges[row + 1]
        cos_t = a + (b - a) * rng.random(n)
        u = (col + rng.random(n)) / self.w
        sin_t = np.sqrt(np.maximum(1.0 - cos_t**2, 0.0))
        local = np.stack(
            [sin_t * np.sin(2 * np.pi * u), cos_t, -sin_t * np.cos(2 * np.pi * u)], axis=1
        )
        return local @ self.orientation.T

    def texel_of(self, dirs: np.ndarray) -> np.ndarray:
        """Flat texel index of world directions (the map's own frame, no filtering)."""
        local = dirs @ self.orientation
        theta = np.arccos(np.clip(local[:, 1], -1.0, 1.0))
        u = np.mod(np.arctan2(local[:, 0], -local[:, 2]) / (2 * np.pi), 1.0)
        row = np.minimum((theta / np.pi * self.h).astype(np.int64), self.h - 1)
        col = np.minimum((u * self.w).astype(np.int64), self.w - 1)
        return row * self.w + col

    def radiance_and_pdf(self, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Texel radiance (N, 3) and ``p_map`` (N,) at world directions."""
        texel = self.texel_of(dirs)
        return self.data.reshape(-1, 3)[texel], self.pdf_texel[texel]


def reference_irradiance(
    mesh: pv.PolyData,
    env: Environment,
    rays: int = 1024,
    seed: int = 0,
    *,
    vertices: np.ndarray | None = None,
    offset: float = 1e-4,
    threads: int | None = None,
    progress=None,
    cancel=None,
    lights: Sequence[NearLight] = (),
) -> ReferenceIrradiance:
    """Shadowed irradiance ``E`` (V, 3) and its standard error at ``vertices`` (default all).

    Parameters
    ----------
    mesh : pyvista.PolyData
        Triangles with point ``Normals`` (as :func:`shvis.mesh.load_mesh` returns).
    env : Environment
        The light; a cube map is resampled to lat-long first.
    rays : int
        Samples per vertex (each one visibility ray when above the horizon).
    seed : int
        Seeds the sampler: the same seed gives the same estimate.
    offset : float
        Ray start off the surface, in bounding-box diagonals.
    threads : int, optional
        Chunks traced at once (default: the cores). Each chunk of
        :data:`VERTICES_PER_CHUNK` vertices draws from its own generator (spawned from
        ``seed`` by chunk index), so the result does not depend on ``threads``.
    progress, cancel : callables, optional
        ``progress(done, total)`` after each chunk; ``cancel()`` returning True stops with
        :class:`~shvis.bake.transfer.BakeCancelled`.
    lights : sequence of SphereLight or RectLight
        Near emitters (world units, as the mesh): ``rays`` more samples each per vertex
        (a sphere: uniform in the solid angle it subtends; a rectangle: uniform in its
        area), each ``L max(0, n . w) V / pdf`` with ``V`` an Embree ray that must reach
        the emitter unblocked. The emitters themselves block nothing.
    """
    if rays < 4 or rays % 2:
        raise ValueError(f"rays must be even and >= 4 (half per strategy), got {rays}")
    if "Normals" not in mesh.point_data:
        raise ValueError("mesh has no point 'Normals': load it with shvis.mesh.load_mesh")
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    ids = np.arange(mesh.n_points) if vertices is None else np.asarray(vertices, dtype=np.int64)
    diag = bbox_diagonal(points)
    sampler = _MapSampler(env)
    starts = range(0, len(ids), VERTICES_PER_CHUNK)
    generators = np.random.SeedSequence(seed).spawn(len(starts))
    mean = np.zeros((len(ids), 3))
    stderr = np.zeros((len(ids), 3))
    half = rays // 2
    scene = RayScene(points, np.asarray(mesh.regular_faces))

    def run(k: int) -> int:
        if cancel is not None and cancel():
            raise BakeCancelled("reference cancelled")
        chunk = slice(starts[k], starts[k] + VERTICES_PER_CHUNK)
        v = ids[chunk]
        rng = np.random.default_rng(generators[k])
        terms = _terms(scene, sampler, rng, points[v], normals[v], rays, offset, diag)
        by_cos, by_map = terms[:, :half], terms[:, half:]
        mean[chunk] = by_cos.mean(axis=1) + by_map.mean(axis=1)
        variance = (by_cos.var(axis=1, ddof=1) + by_map.var(axis=1, ddof=1)) / half
        for light in lights:
            emitted = _emitter_terms(scene, light, rng, points[v], normals[v], rays, offset, diag)
            mean[chunk] += emitted.mean(axis=1)
            variance = variance + emitted.var(axis=1, ddof=1) / rays
        stderr[chunk] = np.sqrt(variance)
        return len(v)

    try:
        with ThreadPoolExecutor(threads or default_threads()) as pool:
            done = 0
            for count in pool.map(run, range(len(starts))):
                done += count
                if progress is not None:
                    progress(done, len(ids))
    finally:
        scene.close()
    return ReferenceIrradiance(ids, mean, stderr, rays)


def _emitter_terms(scene, light, rng, points, normals, rays, offset, diag) -> np.ndarray:
    """Terms ``L max(0, n . w) V / pdf`` (C, rays, 3) of one near emitter, per vertex.

    The emitter draws its own samples (:meth:`~shvis.lighting.local.SphereLight.sample`):
    unit directions, the distance to its surface along each, and ``1 / pdf`` per sample.
    """
    origins = surface_origins(points, normals, offset, diag)
    dirs, reach, inverse_pdf = light.sample(origins, rays, rng)
    cos = np.einsum("ckj,cj->ck", dirs, normals)
    up = (cos > 0) & (inverse_pdf > 0)
    visible = np.zeros(cos.shape, dtype=bool)
    flat = np.flatnonzero(up.ravel())
    if flat.size:
        starts = np.repeat(origins, rays, axis=0)[flat]
        visible.ravel()[flat] = ~scene.occluded(
            starts, dirs.reshape(-1, 3)[flat], reach.ravel()[flat] * (1 - 1e-6)
        )
    weight = np.where(visible, cos, 0.0) * inverse_pdf
    return weight[..., None] * light.radiance[None, None, :]


def _terms(scene, sampler, rng, points, normals, rays, offset, diag) -> np.ndarray:
    """Terms ``L V cos / (p_cos + p_map)`` (C, rays, 3): cosine samples, then map samples."""
    c, half = len(points), rays // 2
    # cosine samples about each normal: frames Rz(a) Ry(b) Rz(random twist) map +Z to n
    z = np.sqrt(rng.random((c, half)))
    phi = 2 * np.pi * rng.random((c, half))
    r = np.sqrt(np.maximum(1.0 - z**2, 0.0))
    local = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)
    alpha = np.arctan2(normals[:, 1], normals[:, 0])
    beta = np.arccos(np.clip(normals[:, 2], -1.0, 1.0))
    frames = zyz_matrices(alpha, beta, 2 * np.pi * rng.random(c))
    cosine_dirs = np.einsum("cij,ckj->cki", frames, local)
    map_dirs = sampler.sample(rng, c * (rays - half)).reshape(c, rays - half, 3)
    dirs = np.concatenate([cosine_dirs, map_dirs], axis=1)
    cos = np.einsum("ckj,cj->ck", dirs, normals)
    radiance, p_map = sampler.radiance_and_pdf(dirs.reshape(-1, 3))
    pdf = np.maximum(cos, 0.0) / np.pi + p_map.reshape(c, rays)
    above = (cos > 0) & (pdf > 0)
    visible = np.zeros((c, rays), dtype=bool)
    flat = np.flatnonzero(above.ravel())
    if flat.size:
        origins = np.repeat(surface_origins(points, normals, offset, diag), rays, axis=0)[flat]
        visible.ravel()[flat] = ~scene.occluded(origins, dirs.reshape(-1, 3)[flat])
    weight = np.where(visible, cos / np.where(above, pdf, 1.0), 0.0)
    return radiance.reshape(c, rays, 3) * weight[..., None]


def placed_references(
    placements: Sequence[Placement],
    env: Environment,
    rays: int = 1024,
    *,
    lights: Sequence[NearLight] = (),
    progress: ProgressFn | None = None,
    cancel: CancelFn | None = None,
) -> list[ReferenceIrradiance]:
    """:func:`reference_irradiance` of every placed mesh under one world's light.

    ``env`` (world frame) and the near ``lights`` (world units) are taken into each mesh's
    frame (:class:`Placement`); each mesh is traced alone (none shadows another), at every
    vertex, seed 0. ``progress(done, total)`` counts vertices over all the meshes;
    ``cancel`` is polled as :func:`reference_irradiance` polls it.
    """
    total = sum(p.mesh.n_points for p in placements)
    done, out = 0, []
    for placement in placements:
        out.append(
            reference_irradiance(
                placement.mesh,
                placement.environment(env),
                rays=rays,
                lights=placement.near_lights(lights),
                progress=None
                if progress is None
                else lambda d, _total, base=done: progress(base + d, total),
                cancel=cancel,
            )
        )
        done += placement.mesh.n_points
    return out
