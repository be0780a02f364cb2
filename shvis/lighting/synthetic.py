"""Synthetic environments with analytic SH coefficients where they exist.

Each is a :class:`SyntheticSky`: a radiance function of world directions plus, when the
function is a zonal shape (caps, lobes, polynomials of ``w . axis``) or a sum of them,
its exact coefficients -- zonal harmonics rotated to their axis. ``to_environment(w)``
samples it at the texel centres of a lat-long map.

* :func:`constant` -- ``L(w) = c``.
* :func:`gradient` -- a sky gradient, quadratic in the up component: zenith, horizon and
  ground radiance at ``w.up = 1, 0, -1`` (band-limited to l = 2).
* :func:`cap` -- a spherical cap of half-angle ``a`` about ``d`` (a sun disc, an area light).
* :func:`lobe` -- ``max(0, w.d)^k``.
* :func:`glow` -- ``exp(kappa (w.d - 1))``, a smooth circumsolar glow (von Mises-Fisher
  shape; coefficients by Gauss-Legendre quadrature of the smooth profile, exact to ~1e-15).
* :func:`checker` -- a high-frequency checker in (theta, phi) about +Y; no closed form.
* :func:`sun_sky` -- gradient plus a sun cap, the demo and default sky.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.special import eval_legendre

from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_directions
from shvis.sh import rotate_zonal
from shvis.sh.conventions import check_dirs, check_lmax

RadianceFn = Callable[[np.ndarray], np.ndarray]
CoeffFn = Callable[[int], np.ndarray]


@dataclass(frozen=True)
class SyntheticSky:
    """A radiance function with (optionally) exact SH coefficients.

    ``radiance(dirs)`` maps (N, 3) world unit vectors to (N, 3) linear RGB;
    ``coefficients(lmax)`` gives (n^2, 3) or is None when no closed form exists.
    """

    name: str
    radiance_fn: RadianceFn
    coefficients_fn: CoeffFn | None

    def radiance(self, dirs: np.ndarray) -> np.ndarray:
        """Radiance (N, 3) at world directions (N, 3)."""
        return self.radiance_fn(check_dirs(dirs))

    def coefficients(self, lmax: int) -> np.ndarray:
        """Exact SH coefficients (n^2, 3); ``ValueError`` when there is no closed form."""
        if self.coefficients_fn is None:
            raise ValueError(f"{self.name} has no closed-form SH coefficients")
        return self.coefficients_fn(check_lmax(lmax))

    @property
    def analytic(self) -> bool:
        """Whether exact coefficients exist."""
        return self.coefficients_fn is not None

    def __add__(self, other: SyntheticSky) -> SyntheticSky:
        both = self.analytic and other.analytic
        return SyntheticSky(
            f"{self.name} + {other.name}",
            lambda d: self.radiance_fn(d) + other.radiance_fn(d),
            (lambda lmax: self.coefficients_fn(lmax) + other.coefficients_fn(lmax))
            if both
            else None,
        )

    def to_environment(self, width: int = 1024) -> Environment:
        """Point-sample at the texel centres of a ``width`` x ``width / 2`` lat-long map."""
        if width < 4 or width % 2:
            raise ValueError(f"width must be even and >= 4, got {width}")
        dirs = latlong_directions(width // 2, width).reshape(-1, 3)
        rgb = self.radiance_fn(dirs).reshape(width // 2, width, 3)
        return Environment.from_array(
            rgb.astype(np.float32), layout="latlong", source=f"synthetic {self.name}"
        )


def _rgb(value: float | tuple[float, float, float]) -> np.ndarray:
    rgb = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(rgb)):
        raise ValueError(f"radiance must be finite, got {value}")
    return rgb


def _axis(direction) -> np.ndarray:
    return check_dirs(np.asarray(direction, dtype=np.float64), "direction")[0]


def zonal_coefficients(
    profile: Callable[[np.ndarray], np.ndarray],
    lmax: int,
    lower: float = -1.0,
    degree: int | None = None,
) -> np.ndarray:
    """``zh_l = 2 pi sqrt((2l+1)/(4 pi)) int_lower^1 P_l(t) h(t) dt`` by Gauss-Legendre.

    Exact when ``h`` is a polynomial of ``degree`` on ``[lower, 1]`` (nodes are chosen
    for degree ``lmax + degree``); ``h`` vanishes below ``lower``.
    """
    nodes = (lmax + (degree if degree is not None else 64)) // 2 + 1
    x, w = np.polynomial.legendre.leggauss(nodes)
    t = lower + (x + 1.0) * (1.0 - lower) / 2.0
    w = w * (1.0 - lower) / 2.0
    ls = np.arange(lmax + 1)
    p = eval_legendre(ls[:, None], t[None, :])
    return 2 * np.pi * np.sqrt((2 * ls + 1) / (4 * np.pi)) * (p @ (w * profile(t)))


def constant(value: float | tuple[float, float, float] = 1.0) -> SyntheticSky:
    """Uniform radiance; coefficient ``c_00 = value sqrt(4 pi)``."""
    rgb = _rgb(value)

    def coeffs(lmax: int) -> np.ndarray:
        out = np.zeros(((lmax + 1) ** 2, 3))
        out[0] = rgb * np.sqrt(4 * np.pi)
        return out

    return SyntheticSky("constant", lambda d: np.broadcast_to(rgb, (len(d), 3)).copy(), coeffs)


def gradient(
    zenith=(0.5, 0.7, 1.2), horizon=(0.9, 0.9, 1.0), ground=(0.25, 0.22, 0.2), up=(0.0, 1.0, 0.0)
) -> SyntheticSky:
    """Quadratic sky ``g0 + g1 t + g2 t^2`` in ``t = w . up``; non-negative (checked)."""
    z, h, g = _rgb(zenith), _rgb(horizon), _rgb(ground)
    axis = _axis(up)
    g0, g1, g2 = h, (z - g) / 2.0, (z + g) / 2.0 - h
    ts = np.linspace(-1, 1, 201)[:, None]
    if np.min(g0 + g1 * ts + g2 * ts**2) < 0:
        raise ValueError("gradient radiance would be negative between ground and zenith")

    def radiance(d: np.ndarray) -> np.ndarray:
        t = (d @ axis)[:, None]
        return g0 + g1 * t + g2 * t * t

    def coeffs(lmax: int) -> np.ndarray:
        zh = np.stack(
            [
                zonal_coefficients(lambda t, k=k: g0[k] + g1[k] * t + g2[k] * t * t, lmax, degree=2)
                for k in range(3)
            ],
            axis=1,
        )
        return np.stack([rotate_zonal(zh[:, k], axis) for k in range(3)], axis=1)

    return SyntheticSky("gradient", radiance, coeffs)


def cap(
    direction=(0.0, 1.0, 0.0),
    half_angle_deg: float = 10.0,
    radiance: float | tuple[float, float, float] = 1.0,
) -> SyntheticSky:
    """Constant ``radiance`` inside the cap ``w . d >= cos(half_angle)``, 0 outside.

    Closed form: ``zh_0 = 2 pi Y00 (1 - c)``, ``zh_l = 2 pi sqrt((2l+1)/(4 pi))
    (P_l-1(c) - P_l+1(c)) / (2l + 1)``, ``c = cos(half_angle)``.
    """
    if not 0 < half_angle_deg <= 180:
        raise ValueError(f"half_angle_deg must be in (0, 180], got {half_angle_deg}")
    axis, rgb = _axis(direction), _rgb(radiance)
    c = np.cos(np.radians(half_angle_deg))

    def radiance_fn(d: np.ndarray) -> np.ndarray:
        return (d @ axis >= c)[:, None] * rgb

    def coeffs(lmax: int) -> np.ndarray:
        return rotate_zonal(cap_zonal(lmax, c), axis)[:, None] * rgb[None, :]

    return SyntheticSky(f"cap {half_angle_deg:g} deg", radiance_fn, coeffs)


def cap_zonal(lmax: int, cos_half_angle) -> np.ndarray:
    """Zonal coefficients (lmax + 1,) of the unit cap ``w_z >= c`` (or (P, lmax + 1) for P c's).

    ``zh_0 = 2 pi Y00 (1 - c)``, ``zh_l = 2 pi sqrt((2l+1)/(4 pi)) (P_l-1(c) - P_l+1(c)) /
    (2l + 1)``.
    """
    c = np.asarray(cos_half_angle, dtype=np.float64)[..., None]
    ls = np.arange(lmax + 1)
    integral = np.where(
        ls == 0, 1.0 - c, (eval_legendre(ls - 1, c) - eval_legendre(ls + 1, c)) / (2 * ls + 1)
    )
    return 2 * np.pi * np.sqrt((2 * ls + 1) / (4 * np.pi)) * integral


def lobe(
    direction=(0.0, 1.0, 0.0), exponent: int = 1, radiance: float | tuple[float, float, float] = 1.0
) -> SyntheticSky:
    """``radiance * max(0, w . d)^k``; exact zonal coefficients (a polynomial on [0, 1])."""
    if exponent < 0 or int(exponent) != exponent:
        raise ValueError(f"exponent must be a non-negative integer, got {exponent}")
    axis, rgb, k = _axis(direction), _rgb(radiance), int(exponent)

    def radiance_fn(d: np.ndarray) -> np.ndarray:
        return (np.maximum(0.0, d @ axis) ** k)[:, None] * rgb

    def coeffs(lmax: int) -> np.ndarray:
        zh = zonal_coefficients(lambda t: t**k, lmax, lower=0.0, degree=k)
        return rotate_zonal(zh, axis)[:, None] * rgb[None, :]

    return SyntheticSky(f"lobe k={k}", radiance_fn, coeffs)


def glow(
    direction=(0.45, 0.6, 0.66),
    kappa: float = 8.0,
    radiance: float | tuple[float, float, float] = 3.0,
) -> SyntheticSky:
    """``radiance * exp(kappa (w . d - 1))``: 1 at ``d``, falling smoothly away from it."""
    if not kappa > 0:
        raise ValueError(f"kappa must be > 0, got {kappa}")
    axis, rgb = _axis(direction), _rgb(radiance)

    def radiance_fn(d: np.ndarray) -> np.ndarray:
        return np.exp(kappa * (d @ axis - 1.0))[:, None] * rgb

    def coeffs(lmax: int) -> np.ndarray:
        zh = zonal_coefficients(
            lambda t: np.exp(kappa * (t - 1.0)), lmax, degree=int(4 * kappa) + 64
        )
        return rotate_zonal(zh, axis)[:, None] * rgb[None, :]

    return SyntheticSky(f"glow kappa={kappa:g}", radiance_fn, coeffs)


def checker(
    n_theta: int = 16, n_phi: int = 32, low: float = 0.1, high: float = 1.0
) -> SyntheticSky:
    """A checker of ``n_theta x n_phi`` cells in (theta from +Y, phi about +Y)."""
    lo, hi = _rgb(low), _rgb(high)

    def radiance_fn(d: np.ndarray) -> np.ndarray:
        theta = np.arccos(np.clip(d[:, 1], -1, 1))
        phi = np.mod(np.arctan2(d[:, 0], -d[:, 2]), 2 * np.pi)
        cell = (np.floor(theta / np.pi * n_theta) + np.floor(phi / (2 * np.pi) * n_phi)) % 2
        return np.where(cell[:, None] > 0, hi, lo)

    return SyntheticSky(f"checker {n_theta}x{n_phi}", radiance_fn, None)


def sun_sky(
    sun_direction=(0.45, 0.6, 0.66),
    sun_radius_deg: float = 2.5,
    sun_radiance=(900.0, 820.0, 700.0),
    zenith=(0.35, 0.55, 1.1),
    horizon=(0.9, 0.95, 1.05),
    ground=(0.22, 0.2, 0.18),
) -> SyntheticSky:
    """The default sky: a gradient and a small, very bright sun disc (cap)."""
    return gradient(zenith, horizon, ground) + cap(sun_direction, sun_radius_deg, sun_radiance)
