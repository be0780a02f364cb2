"""Lights near the objects (thesis part II, 3.2): spherical emitters and their SH.

Seen from a point, from many points, or from one point with per-vertex distance
weighting. A :class:`SphereLight` (``position`` in world units, ``radius``, uniform
``radiance`` RGB) seen from a point ``p`` at distance ``d`` is a cap of half-angle ``a =
asin(r / d)`` around the unit direction ``w = (c - p) / d``: its SH are the cap's
closed-form zonal coefficients turned to ``w``
(:func:`shvis.lighting.synthetic.cap_zonal`), and a surface facing it with the whole
sphere above its horizon receives ``E = pi L sin^2 a cos theta = pi L (r/d)^2 cos
theta`` (``theta`` the angle between its normal and ``w``). The ways to light a whole
mesh with it (compared by ``shvis bench dynamic``):

* **single point**: the SH at the object's origin ``o``, for every vertex (an
  environment at infinity);
* **distance weighting** (thesis 3.2.2): that same SH, each vertex's share scaled by
  ``(|c - o| / |c - p_v|)^(2 s)`` (``s``: strength; 1 = the inverse-square law) -- the
  direction stays the one seen from ``o``;
* **radiance sampling** (Sloan et al. 2002): the SH at K sample points, each vertex
  interpolating them with inverse-square-distance weights.

Lambert's five-times rule (thesis 4.1.1): beyond five times its size a source may be
treated as distant -- the chart shows the error each method leaves at each ``d / r``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shvis.lighting.synthetic import cap_zonal
from shvis.sh.basis import eval_basis


@dataclass(frozen=True, eq=False)
class SphereLight:
    """A uniform spherical emitter: ``position`` (3,), ``radius`` > 0, ``radiance`` RGB."""

    position: np.ndarray
    radius: float
    radiance: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.asarray(self.position, dtype=np.float64))
        object.__setattr__(
            self, "radiance", np.broadcast_to(np.asarray(self.radiance, float), (3,)).copy()
        )
        if not self.radius > 0:
            raise ValueError(f"radius must be > 0, got {self.radius}")

    def seen_from(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit directions (P, 3) towards the centre, distances (P,), half-angles (P,)."""
        offset = self.position[None, :] - np.atleast_2d(np.asarray(points, dtype=np.float64))
        distance = np.linalg.norm(offset, axis=1)
        if np.any(distance <= self.radius):
            raise ValueError("a point lies inside the sphere light")
        return offset / distance[:, None], distance, np.arcsin(self.radius / distance)

    def sh_at(self, points: np.ndarray, lmax: int) -> np.ndarray:
        """SH radiance (P, n, 3) of the light as seen from each point (nothing else)."""
        w, _, half = self.seen_from(points)
        zh = cap_zonal(lmax, np.cos(half))  # (P, lmax + 1)
        ls = np.arange(lmax + 1)
        factors = np.repeat(np.sqrt(4.0 * np.pi / (2 * ls + 1))[None] * zh, 2 * ls + 1, axis=1)
        return (eval_basis(w, lmax) * factors)[:, :, None] * self.radiance[None, None, :]

    def irradiance_at(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Unoccluded irradiance (P, 3): ``pi L sin^2 a cos theta``.

        Exact while the whole sphere is above the surface's horizon (``cos theta >= sin
        a``); ValueError otherwise.
        """
        w, _, half = self.seen_from(points)
        cos = np.einsum("ij,ij->i", np.atleast_2d(normals), w)
        if np.any(cos < np.sin(half) - 1e-12):
            raise ValueError("the sphere crosses a surface's horizon: no closed form")
        return (np.pi * np.sin(half) ** 2 * cos)[:, None] * self.radiance[None, :]


def distance_weights(
    light: SphereLight, points: np.ndarray, origin: np.ndarray, strength: float = 1.0
) -> np.ndarray:
    """The thesis' per-vertex weights (P,): ``(|c - o| / |c - p|)^(2 strength)``."""
    _, d_points, _ = light.seen_from(points)
    _, d_origin, _ = light.seen_from(np.asarray(origin, float)[None])
    return (d_origin[0] / d_points) ** (2.0 * strength)


def sampled_sh(
    light: SphereLight, points: np.ndarray, samples: np.ndarray, lmax: int
) -> np.ndarray:
    """Radiance sampling: per-point SH (P, n, 3) interpolated from K ``samples`` (K, 3).

    Weights ``1 / |p - q_k|^2``, normalised (a point on a sample takes it alone).
    """
    at_samples = light.sh_at(samples, lmax)  # (K, n, 3)
    d2 = ((np.asarray(points)[:, None, :] - np.asarray(samples)[None]) ** 2).sum(axis=2)
    weights = 1.0 / np.maximum(d2, 1e-24)
    weights /= weights.sum(axis=1, keepdims=True)
    return np.einsum("pk,knc->pnc", weights, at_samples)


@dataclass(frozen=True)
class LocalLighting:
    """A near lamp as one mesh sees it, in the mesh's object frame.

    ``sh`` (n, 3): the lamp's SH seen from ``origin``; ``weights`` (N,): each vertex's
    distance weight ``(|c - o| / |c - p_v|)^(2 strength)`` (all 1 at strength 0: the single
    point); ``position`` the lamp's centre ``c``.
    """

    sh: np.ndarray
    weights: np.ndarray
    position: np.ndarray
    origin: np.ndarray
    strength: float


def local_lighting(
    light: SphereLight, points: np.ndarray, origin: np.ndarray, lmax: int, strength: float = 1.0
) -> LocalLighting:
    """:class:`LocalLighting` of ``light`` for a mesh's ``points`` about its ``origin``.

    Everything in one frame (the object's); ``strength`` is the thesis' weighting exponent.
    """
    origin = np.asarray(origin, dtype=np.float64)
    return LocalLighting(
        light.sh_at(origin[None], lmax)[0],
        distance_weights(light, points, origin, strength),
        light.position.copy(),
        origin,
        float(strength),
    )
