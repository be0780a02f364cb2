"""Shadows of the lights taken out of a map: per-vertex visibility of each light's texels.

A :class:`~shvis.lighting.DirectionalLight` is the texels it came from, each with its
share ``w^c_t`` of the light's flux in channel ``c``. Its *cosine visibility* at a vertex
of normal ``n`` is ``C_kc(v) = sum_t w^c_t V(d_t) max(0, n . d_t)``, so the direct
irradiance is ``sum_k irradiance_kc C_kc`` (:func:`light_irradiance`) for a light of any
shape and colour: a sun and its glow, a window, blue sky beside a white cloud.

It is estimated as the exact unshadowed value minus what the blocked shadow rays take
away (the visibility's complement as a control variate):
``C_kc = u_kc(n) - (1/S) sum_s r_sc (1 - V_s) max(0, n . w_s)``, with
``u_kc(n) = sum_t w^c_t max(0, n . d_t)`` in closed form
(:meth:`~shvis.lighting.DirectionalLight.cosine_factor`) and ``S`` rays ``w_s`` drawn from
the light's own luminance flux, each weighing channel ``c`` by ``r_sc = w^c_t / w_t``
(:meth:`~shvis.lighting.DirectionalLight.shadow_rays`; ``S`` follows the light's spread,
:func:`~shvis.lighting.lights.shadow_ray_count`). A vertex no ray of which is blocked gets
the exact unshadowed value -- no streaks of ray noise on the lit side -- and the estimate
is clipped to ``[0, u_kc]``. Rays under the horizon (``n . w <= 0``) count 0 untraced. The
residual environment's SH shading is added to the direct term for the hybrid picture.

Ray origins are lifted by ``offset`` (fraction of the bounding-box diagonal) along the
vertex normal, as in the transfer bake (:func:`shvis.mesh.rays.surface_origins`).
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pyvista as pv

from shvis.lighting.lights import BASE_SHADOW_RAYS, DirectionalLight, shadow_ray_count
from shvis.mesh.rays import RayScene, bbox_diagonal, surface_origins


def light_visibility(
    mesh: pv.PolyData,
    lights: Sequence[DirectionalLight],
    samples: int = BASE_SHADOW_RAYS,
    offset: float = 1e-4,
    vertices: np.ndarray | None = None,
    scene: RayScene | None = None,
) -> np.ndarray:
    """(N, K, 3) float: each light's cosine visibility ``C_k`` per channel at each vertex.

    ``samples`` is the ray count of the narrowest light; each light gets
    :func:`~shvis.lighting.lights.shadow_ray_count` ``(light, samples)``. With ``vertices``
    only those rows, (V, K, 3), in that order; ``scene`` reuses a built Embree scene of ``mesh``.
    """
    tracer = ShadowTracer(mesh, samples, offset, scene=scene)
    try:
        ids = np.arange(mesh.n_points) if vertices is None else np.asarray(vertices, np.int64)
        return tracer.trace(lights, ids)
    finally:
        tracer.close()


class ShadowTracer:
    """The estimator of the module docstring for one mesh, its rays' origins kept.

    Built once per mesh (points, normals, origins and the Embree scene), then
    :meth:`trace` gives any lights' visibility at any vertices; a vertex's value depends on
    nothing else (not on which others are traced with it, nor on ``threads``), so tracing
    in chunks gives the same numbers as one call, bit for bit. ``threads``: Embree queries
    of one call split over that many threads (embreex releases the GIL while tracing).
    """

    def __init__(
        self,
        mesh: pv.PolyData,
        samples: int = BASE_SHADOW_RAYS,
        offset: float = 1e-4,
        threads: int = 1,
        scene: RayScene | None = None,
    ) -> None:
        if samples < 1:
            raise ValueError(f"samples must be >= 1, got {samples}")
        if threads < 1:
            raise ValueError(f"threads must be >= 1, got {threads}")
        points = np.asarray(mesh.points, dtype=np.float64)
        self.samples = samples
        self.normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
        self.origins = surface_origins(points, self.normals, offset, bbox_diagonal(points))
        self._own_scene = scene is None
        if scene is None:
            scene = RayScene(points, np.asarray(mesh.regular_faces, dtype=np.int64))
        self.scene = scene
        self._pool = ThreadPoolExecutor(threads) if threads > 1 else None
        self._threads = threads

    def trace(self, lights: Sequence[DirectionalLight], ids: np.ndarray) -> np.ndarray:
        """(V, K, 3) cosine visibility of ``lights`` (object frame) at vertices ``ids``."""
        ids = np.asarray(ids, dtype=np.int64)
        normals, origins = self.normals[ids], self.origins[ids]
        out = np.zeros((len(ids), len(lights), 3))
        for k, light in enumerate(lights):
            exact = light.cosine_factor(normals)  # (V, 3): every ray free
            facing = np.flatnonzero(exact.max(axis=1) > 0)
            if facing.size == 0:
                continue
            dirs, ratios = light.shadow_rays(shadow_ray_count(light, self.samples))
            cosine = np.maximum(np.einsum("fi,si->fs", normals[facing], dirs), 0.0)  # (F, S)
            rows, cols = np.nonzero(cosine > 0)
            blocked = np.zeros_like(cosine)
            blocked[rows, cols] = self._occluded(origins[facing][rows], dirs[cols])
            # the blocked rays' share (F, 3); einsum, not BLAS: the same sum for every row
            removed = np.einsum("fs,sc->fc", cosine * blocked, ratios) / len(dirs)
            out[facing, k] = np.clip(exact[facing] - removed, 0.0, exact[facing])
        return out

    def _occluded(self, origins: np.ndarray, dirs: np.ndarray) -> np.ndarray:
        """Embree's answer per ray, the rays split over the threads."""
        if self._pool is None or len(origins) < 2 * self._threads:
            return self.scene.occluded(origins, dirs)
        cuts = np.linspace(0, len(origins), self._threads + 1).astype(int)
        parts = [slice(a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
        answers = self._pool.map(lambda s: self.scene.occluded(origins[s], dirs[s]), parts)
        return np.concatenate(list(answers))

    def close(self) -> None:
        """Release the threads and the Embree scene (unless it was handed in)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        if self._own_scene:
            self.scene.close()


def light_irradiance(lights: Sequence[DirectionalLight], visibility: np.ndarray) -> np.ndarray:
    """Direct irradiance (N, 3) of the lights: ``sum_k E_k C_k`` per channel.

    ``visibility``: (N, K, 3) cosine visibility per light and channel.
    """
    visibility = np.asarray(visibility, dtype=np.float64)
    if not lights:
        return np.zeros((len(visibility), 3))
    out = visibility[:, 0] * np.asarray(lights[0].irradiance, dtype=np.float64)
    for k, light in enumerate(lights[1:], start=1):
        out += visibility[:, k] * np.asarray(light.irradiance, dtype=np.float64)
    return out


class LightShadows:
    """Per-vertex visibility of lights for one mesh, traced again only when needed.

    The mesh's Embree scene is built once; :meth:`visibility` traces each light whose
    object-frame direction or radius changed since the last call and reuses the rest.
    """

    def __init__(
        self, mesh: pv.PolyData, samples: int = BASE_SHADOW_RAYS, offset: float = 1e-4
    ) -> None:
        self.mesh = mesh
        self.samples = samples
        self.offset = offset
        self._tracer: ShadowTracer | None = None
        self._cache: dict[tuple, np.ndarray] = {}
        #: Lights traced by the last :meth:`visibility` call (0: every light was cached).
        self.traced = 0

    def visibility(self, lights: Sequence[DirectionalLight]) -> np.ndarray:
        """(N, K, 3) cosine visibility ``C_k`` of each object-frame light at each vertex."""
        out = np.zeros((self.mesh.n_points, len(lights), 3))
        cache, self.traced = {}, 0
        for k, light in enumerate(lights):
            key = light_key(light)
            if key not in self._cache:
                if self._tracer is None:
                    self._tracer = ShadowTracer(self.mesh, self.samples, self.offset)
                self._cache[key] = self._tracer.trace([light], np.arange(self.mesh.n_points))[:, 0]
                self.traced += 1
            cache[key] = out[:, k] = self._cache[key]
        self._cache = cache  # only the current lights stay cached
        return out

    def close(self) -> None:
        """Release the Embree scene."""
        if self._tracer is not None:
            self._tracer.close()
            self._tracer = None


def light_key(light: DirectionalLight) -> tuple:
    """What a light's shadows depend on, rounded: its direction, radius and lobes."""
    return (
        *np.round(light.direction, 12),
        round(light.radius, 12),
        *np.round(light.lobes[:, :4].ravel(), 12),
    )
