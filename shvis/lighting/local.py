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

from dataclasses import dataclass, replace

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

    def transformed(self, rotation: np.ndarray, shift: np.ndarray) -> SphereLight:
        """The lamp moved by ``x -> rotation x + shift`` (into another frame, or dragged)."""
        return replace(self, position=np.asarray(rotation) @ self.position + shift)

    def seen_from(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit directions (P, 3) towards the centre, distances (P,), half-angles (P,)."""
        offset = self.position[None, :] - np.atleast_2d(np.asarray(points, dtype=np.float64))
        distance = np.linalg.norm(offset, axis=1)
        if np.any(distance <= self.radius):
            raise ValueError("a point lies inside the sphere light")
        return offset / distance[:, None], distance, np.arcsin(self.radius / distance)

    def sample(
        self, points: np.ndarray, count: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``count`` directions (P, count, 3) per point, uniform in the subtended cone.

        Also the distance to the sphere's near surface along each (P, count) and ``1 / pdf``
        = the cone's solid angle (P, count).
        """
        axis, distance, half_angle = self.seen_from(points)
        cos_a = np.cos(half_angle)
        z = 1 - rng.random((len(axis), count)) * (1 - cos_a)[:, None]
        phi = 2 * np.pi * rng.random((len(axis), count))
        r = np.sqrt(np.maximum(1 - z**2, 0.0))
        t, b = _frames(axis)
        dirs = (
            (r * np.cos(phi))[..., None] * t[:, None]
            + (r * np.sin(phi))[..., None] * b[:, None]
            + z[..., None] * axis[:, None]
        )
        d = distance[:, None]
        reach = d * z - np.sqrt(np.maximum(self.radius**2 - d**2 * (1 - z**2), 0.0))
        omega = np.broadcast_to((2 * np.pi * (1 - cos_a))[:, None], z.shape)
        return dirs, reach, omega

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


@dataclass(frozen=True, eq=False)
class RectLight:
    """A uniform one-sided rectangular emitter (a window, a soft box).

    ``position`` (3,) its centre, ``u`` and ``v`` (3,) its half-edge vectors (orthogonal),
    ``radiance`` RGB; it emits towards ``u x v``.
    """

    position: np.ndarray
    u: np.ndarray
    v: np.ndarray
    radiance: np.ndarray

    def __post_init__(self) -> None:
        for name in ("position", "u", "v"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))
        object.__setattr__(
            self, "radiance", np.broadcast_to(np.asarray(self.radiance, float), (3,)).copy()
        )
        if abs(self.u @ self.v) > 1e-9 * np.linalg.norm(self.u) * np.linalg.norm(self.v):
            raise ValueError("u and v must be orthogonal")
        if not np.linalg.norm(np.cross(self.u, self.v)) > 0:
            raise ValueError("u and v must span a rectangle")

    def transformed(self, rotation: np.ndarray, shift: np.ndarray) -> RectLight:
        """The window moved by ``x -> rotation x + shift``: centre and edges turned."""
        r = np.asarray(rotation, dtype=np.float64)
        return replace(self, position=r @ self.position + shift, u=r @ self.u, v=r @ self.v)

    @property
    def normal(self) -> np.ndarray:
        """The unit direction it emits towards."""
        n = np.cross(self.u, self.v)
        return n / np.linalg.norm(n)

    @property
    def area(self) -> float:
        """Its area (4 |u| |v|)."""
        return float(4 * np.linalg.norm(self.u) * np.linalg.norm(self.v))

    def corners(self) -> np.ndarray:
        """The four corners (4, 3), counter-clockwise seen from the lit side."""
        c, u, v = self.position, self.u, self.v
        return np.array([c - u - v, c + u - v, c + u + v, c - u + v])

    def seen_from(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit directions (P, 3) towards the centre, distances (P,), and zeros (no cone)."""
        offset = self.position[None, :] - np.atleast_2d(np.asarray(points, dtype=np.float64))
        distance = np.linalg.norm(offset, axis=1)
        return offset / distance[:, None], distance, np.zeros(len(distance))

    def sample(
        self, points: np.ndarray, count: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``count`` directions (P, count, 3) per point towards points uniform on the area.

        Also the distances to them (P, count) and ``1 / pdf = A cos_e / r^2`` per sample,
        0 for the back of the emitter.
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        s, t = rng.random((2, len(p), count)) * 2 - 1
        on = self.position + s[..., None] * self.u + t[..., None] * self.v
        offset = on - p[:, None, :]
        distance = np.linalg.norm(offset, axis=2)
        dirs = offset / distance[..., None]
        cos_e = np.maximum(-(dirs @ self.normal), 0.0)  # seen from its lit side
        return dirs, distance, self.area * cos_e / distance**2

    def irradiance_at(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Unoccluded irradiance (P, 3) by Lambert's polygon formula.

        ``E = (L / 2) sum_i theta_i (g_i . n)`` over the edges, ``g_i`` the unit normal of
        the plane through the point and edge ``i``, ``theta_i`` the edge's angle. Exact while
        the rectangle is wholly above the surface's horizon and the point on its lit side.
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        n = np.atleast_2d(np.asarray(normals, dtype=np.float64))
        corners = self.corners()[::-1]  # clockwise from the lit side: g_i points to the light
        a = corners[None, :, :] - p[:, None, :]
        a /= np.linalg.norm(a, axis=2, keepdims=True)
        b = np.roll(a, -1, axis=1)
        cross = np.cross(a, b)
        sin = np.linalg.norm(cross, axis=2)
        theta = np.arctan2(sin, np.einsum("pij,pij->pi", a, b))
        g = cross / np.maximum(sin, 1e-300)[..., None]
        total = 0.5 * np.einsum("pi,pij,pj->p", theta, g, n)
        return np.maximum(total, 0.0)[:, None] * self.radiance[None, :]

    def sh_at(self, points: np.ndarray, lmax: int, grid: int = 48) -> np.ndarray:
        """SH radiance (P, n, 3) seen from each point: the area integral on a midpoint grid.

        ``sum_k L Y(w_k) A_k cos_e / r^2`` over ``grid x grid`` cells (the rectangle's solid
        angle, exact as the grid refines).
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        st = (np.arange(grid) + 0.5) / grid * 2 - 1
        s, t = np.meshgrid(st, st, indexing="ij")
        on = self.position + s.reshape(-1, 1) * self.u + t.reshape(-1, 1) * self.v  # (G, 3)
        out = np.zeros((len(p), (lmax + 1) ** 2, 3))
        for i, q in enumerate(p):
            offset = on - q
            r2 = np.einsum("ij,ij->i", offset, offset)
            w = offset / np.sqrt(r2)[:, None]
            weight = self.area / len(on) * np.maximum(-(w @ self.normal), 0.0) / r2
            out[i] = (eval_basis(w, lmax) * weight[:, None]).sum(axis=0)[:, None] * self.radiance
        return out


#: The near emitters the reference and the per-vertex methods take.
NearLight = SphereLight | RectLight


def _frames(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents and bitangents (P, 3) orthogonal to each unit ``axis`` (P, 3)."""
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t = np.cross(helper, axis)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(axis, t)


def distance_weights(
    light: NearLight, points: np.ndarray, origin: np.ndarray, strength: float = 1.0
) -> np.ndarray:
    """The thesis' per-vertex weights (P,): ``(|c - o| / |c - p|)^(2 strength)``."""
    _, d_points, _ = light.seen_from(points)
    _, d_origin, _ = light.seen_from(np.asarray(origin, float)[None])
    return (d_origin[0] / d_points) ** (2.0 * strength)


def sampled_sh(light: NearLight, points: np.ndarray, samples: np.ndarray, lmax: int) -> np.ndarray:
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
    light: NearLight, points: np.ndarray, origin: np.ndarray, lmax: int, strength: float = 1.0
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
