"""Shadows of the lights taken out of a map: per-vertex visibility of each light's disc.

For a :class:`~shvis.lighting.DirectionalLight` of angular radius ``r`` the *cosine
visibility* ``C_k(v) = (1/S) sum_s V_s max(0, n . w_s)`` averages, over ``S = samples``
shadow rays ``w_s`` spread evenly over the light's disc (a spherical-Fibonacci spiral in
``cos`` over the cone of half-angle ``r``: equal solid angle each), whether the ray leaves
the mesh times its cosine. So the direct irradiance of a uniform disc is ``sum_k
irradiance_k C_k`` (:func:`light_irradiance`) -- right also where the disc straddles a
vertex's horizon, which the point law ``max(0, n . d) V`` gets wrong by a third a degree
above it and misses entirely just below it. Rays under the horizon (``n . w <= 0``) count 0
untraced; a vertex whose horizon hides the whole disc (``n . d <= -sin r``) gets 0. The
residual environment's SH shading is added to the direct term for the hybrid picture.

Ray origins are lifted by ``offset`` (fraction of the bounding-box diagonal) along the
vertex normal, as in the transfer bake.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyvista as pv

from shvis.lighting.lights import DirectionalLight
from shvis.mesh.rays import RayScene, bbox_diagonal, surface_origins

GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))


def _tangent_frame(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangent and bitangent of the unit vector ``d`` (3,), with ``t x b = d``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t = np.cross(helper, d)
    t /= np.linalg.norm(t)
    return t, np.cross(d, t)


def cone_directions(direction: np.ndarray, radius: float, samples: int) -> np.ndarray:
    """``samples`` unit directions (S, 3) spread evenly over the cone about ``direction``."""
    k = np.arange(samples) + 0.5
    cos_t = 1.0 - (1.0 - np.cos(radius)) * k / samples
    sin_t = np.sqrt(np.maximum(1.0 - cos_t**2, 0.0))
    phi = GOLDEN_ANGLE * np.arange(samples)
    d = np.asarray(direction, float)
    t, b = _tangent_frame(d)
    return (
        sin_t[:, None] * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b) + cos_t[:, None] * d
    )


def light_visibility(
    mesh: pv.PolyData,
    lights: Sequence[DirectionalLight],
    samples: int = 16,
    offset: float = 1e-4,
    vertices: np.ndarray | None = None,
    scene: RayScene | None = None,
) -> np.ndarray:
    """(N, K) float: each light's cosine visibility ``C_k`` at each vertex (module docstring).

    With ``vertices`` only those rows, (V, K), in that order; ``scene`` reuses a built
    Embree scene of ``mesh``.
    """
    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    faces = np.asarray(mesh.regular_faces, dtype=np.int64)
    ids = np.arange(len(points)) if vertices is None else np.asarray(vertices, dtype=np.int64)
    normals = normals[ids]
    origins = surface_origins(points[ids], normals, offset, bbox_diagonal(points))
    out = np.zeros((len(ids), len(lights)))
    own_scene = scene is None
    scene = RayScene(points, faces) if own_scene else scene
    try:
        for k, light in enumerate(lights):
            radius = max(light.radius, 0.0)
            facing = np.flatnonzero(normals @ light.direction > -np.sin(radius))
            if facing.size == 0:
                continue
            dirs = cone_directions(light.direction, radius, samples)
            cosine = np.maximum(normals[facing] @ dirs.T, 0.0)  # (F, S)
            up = cosine > 0
            rows, cols = np.nonzero(up)
            free = np.zeros_like(up)
            free[rows, cols] = ~scene.occluded(origins[facing][rows], dirs[cols])
            out[facing, k] = (cosine * free).mean(axis=1)
    finally:
        if own_scene:
            scene.close()
    return out


def light_irradiance(lights: Sequence[DirectionalLight], visibility: np.ndarray) -> np.ndarray:
    """Direct irradiance (N, 3) of the lights: ``sum_k E_k C_k`` (``visibility``: (N, K) C)."""
    visibility = np.asarray(visibility, dtype=np.float64)
    if not lights:
        return np.zeros((len(visibility), 3))
    return visibility @ np.array([light.irradiance for light in lights], dtype=np.float64)


class LightShadows:
    """Per-vertex visibility of lights for one mesh, traced again only when needed.

    The mesh's Embree scene is built once; :meth:`visibility` traces each light whose
    object-frame direction or radius changed since the last call and reuses the rest. Used
    by the render path, which asks after every light or object rotation.
    """

    def __init__(self, mesh: pv.PolyData, samples: int = 16, offset: float = 1e-4) -> None:
        self.mesh = mesh
        self.samples = samples
        self.offset = offset
        self._scene: RayScene | None = None
        self._cache: dict[tuple, np.ndarray] = {}
        #: Lights traced by the last :meth:`visibility` call (0: every light was cached).
        self.traced = 0

    def visibility(self, lights: Sequence[DirectionalLight]) -> np.ndarray:
        """(N, K) cosine visibility ``C_k`` of each object-frame light at each vertex."""
        out = np.zeros((self.mesh.n_points, len(lights)))
        cache, self.traced = {}, 0
        for k, light in enumerate(lights):
            key = (*np.round(light.direction, 12), round(light.radius, 12))
            if key not in self._cache:
                if self._scene is None:
                    self._scene = RayScene(
                        np.asarray(self.mesh.points, dtype=np.float64),
                        np.asarray(self.mesh.regular_faces, dtype=np.int64),
                    )
                self._cache[key] = light_visibility(
                    self.mesh, [light], self.samples, self.offset, scene=self._scene
                )[:, 0]
                self.traced += 1
            cache[key] = out[:, k] = self._cache[key]
        self._cache = cache  # only the current lights stay cached
        return out

    def close(self) -> None:
        """Release the Embree scene."""
        if self._scene is not None:
            self._scene.close()
            self._scene = None
