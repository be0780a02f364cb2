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
    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    faces = np.asarray(mesh.regular_faces, dtype=np.int64)
    ids = np.arange(len(points)) if vertices is None else np.asarray(vertices, dtype=np.int64)
    normals = normals[ids]
    origins = surface_origins(points[ids], normals, offset, bbox_diagonal(points))
    out = np.zeros((len(ids), len(lights), 3))
    own_scene = scene is None
    scene = RayScene(points, faces) if own_scene else scene
    try:
        for k, light in enumerate(lights):
            exact = light.cosine_factor(normals)  # (V, 3): every ray free
            facing = np.flatnonzero(exact.max(axis=1) > 0)
            if facing.size == 0:
                continue
            dirs, ratios = light.shadow_rays(shadow_ray_count(light, samples))
            cosine = np.maximum(normals[facing] @ dirs.T, 0.0)  # (F, S)
            rows, cols = np.nonzero(cosine > 0)
            blocked = np.zeros_like(cosine)
            blocked[rows, cols] = scene.occluded(origins[facing][rows], dirs[cols])
            removed = (cosine * blocked) @ ratios / len(dirs)  # (F, 3): the blocked rays' share
            out[facing, k] = np.clip(exact[facing] - removed, 0.0, exact[facing])
    finally:
        if own_scene:
            scene.close()
    return out


def light_irradiance(lights: Sequence[DirectionalLight], visibility: np.ndarray) -> np.ndarray:
    """Direct irradiance (N, 3) of the lights: ``sum_k E_k C_k`` per channel.

    ``visibility``: (N, K, 3) cosine visibility per light and channel.
    """
    visibility = np.asarray(visibility, dtype=np.float64)
    if not lights:
        return np.zeros((len(visibility), 3))
    irradiance = np.array([light.irradiance for light in lights], dtype=np.float64)
    return np.einsum("nkc,kc->nc", visibility, irradiance)


class LightShadows:
    """Per-vertex visibility of lights for one mesh, traced again only when needed.

    The mesh's Embree scene is built once; :meth:`visibility` traces each light whose
    object-frame direction or radius changed since the last call and reuses the rest. Used
    by the render path, which asks after every light or object rotation.
    """

    def __init__(
        self, mesh: pv.PolyData, samples: int = BASE_SHADOW_RAYS, offset: float = 1e-4
    ) -> None:
        self.mesh = mesh
        self.samples = samples
        self.offset = offset
        self._scene: RayScene | None = None
        self._cache: dict[tuple, np.ndarray] = {}
        #: Lights traced by the last :meth:`visibility` call (0: every light was cached).
        self.traced = 0

    def visibility(self, lights: Sequence[DirectionalLight]) -> np.ndarray:
        """(N, K, 3) cosine visibility ``C_k`` of each object-frame light at each vertex."""
        out = np.zeros((self.mesh.n_points, len(lights), 3))
        cache, self.traced = {}, 0
        for k, light in enumerate(lights):
            key = (
                *np.round(light.direction, 12),
                round(light.radius, 12),
                *np.round(light.lobes[:, :4].ravel(), 12),
            )
            if key not in self._cache:
                if self._scene is None:
                    self._scene = RayScene(
                        np.asarray(self.mesh.points, dtype=np.float64),
                        np.asarray(self.mesh.regular_faces, dtype=np.int64),
                    )
                self._cache[key] = light_visibility(
                    self.mesh, [light], self.samples, self.offset, scene=self._scene
                )[:, 0, :]
                self.traced += 1
            cache[key] = out[:, k] = self._cache[key]
        self._cache = cache  # only the current lights stay cached
        return out

    def close(self) -> None:
        """Release the Embree scene."""
        if self._scene is not None:
            self._scene.close()
            self._scene = None
