"""Windowing (band attenuation) of SH coefficients against truncation ringing.

A window is a per-band factor ``w_l`` (shape (lmax + 1,), ``w_0 = 1``) applied to every
order of band ``l``. ``strength = 0`` is the identity for every kind; larger strengths blur
more. With ``W = (lmax + 1) / strength`` the cutoff band:

* ``"hanning"``: ``w_l = (1 + cos(pi l / W)) / 2`` for ``l < W``, else 0;
* ``"lanczos"``: ``w_l = sinc(l / W)`` for ``l < W``, else 0;
* ``"gaussian"``: ``w_l = exp(-strength l (l + 1))``;
* ``"laplacian"``: Sloan's penalty on the squared Laplacian, ``w_l = 1 / (1 + strength
  l^2 (l + 1)^2)`` ("Stupid spherical harmonics tricks", 2008).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shvis.sh.conventions import check_coeffs, check_lmax, lmax_of
from shvis.sh.projection import reconstruct
from shvis.sh.sampling import gauss_legendre

WINDOW_KINDS = ("hanning", "lanczos", "gaussian", "laplacian")


def window(lmax: int, kind: str = "lanczos", strength: float = 1.0) -> np.ndarray:
    """Per-band factors ``w_l`` (lmax + 1,) of a window kind (see module docstring)."""
    lmax = check_lmax(lmax)
    if not np.isfinite(strength) or strength < 0:
        raise ValueError(f"strength must be finite and >= 0, got {strength}")
    l = np.arange(lmax + 1, dtype=np.float64)
    if kind in ("hanning", "lanczos"):
        x = l * strength / (lmax + 1)  # l / W
        shape = 0.5 * (1.0 + np.cos(np.pi * x)) if kind == "hanning" else np.sinc(x)
        return np.where(x < 1.0, shape, 0.0)
    if kind == "gaussian":
        return np.exp(-strength * l * (l + 1))
    if kind == "laplacian":
        return 1.0 / (1.0 + strength * l**2 * (l + 1) ** 2)
    raise ValueError(f"unknown window kind {kind!r}; choose one of {', '.join(WINDOW_KINDS)}")


def apply_window(coeffs: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Multiply every band ``l`` of (n,) or (n, C) coefficients by ``factors[l]``."""
    c = check_coeffs(coeffs)
    lmax = lmax_of(c.shape[0])
    if len(factors) < lmax + 1:
        raise ValueError(f"window has {len(factors)} bands, coefficients need {lmax + 1}")
    l = np.arange(lmax + 1)
    per = np.repeat(np.asarray(factors)[: lmax + 1], 2 * l + 1)
    return c * (per if c.ndim == 1 else per[:, None])


@dataclass(frozen=True)
class DeringResult:
    """Outcome of :func:`dering`: the window used and the reconstruction minima."""

    coeffs: np.ndarray
    kind: str
    strength: float
    factors: np.ndarray
    min_before: float
    min_after: float


def reconstruction_minimum(coeffs: np.ndarray, grid_lmax: int | None = None) -> float:
    """Minimum of the reconstruction over all channels on a dense Gauss-Legendre grid."""
    c = check_coeffs(coeffs)
    lmax = lmax_of(c.shape[0])
    dirs, _ = gauss_legendre(grid_lmax or max(4 * lmax, 32))
    return float(np.min(reconstruct(c, dirs)))


def dering(
    coeffs: np.ndarray, kind: str = "lanczos", tol: float = 1e-9, iterations: int = 40
) -> DeringResult:
    """Weakest window of ``kind`` whose reconstruction is non-negative on a dense grid.

    Bisects the strength (doubling the bracket first) until the minimum is within
    ``-tol * c_00 Y_00`` of zero. Coefficients that already reconstruct non-negative come
    back unchanged with strength 0. Raises ``ValueError`` if even the DC term is negative.
    """
    c = check_coeffs(coeffs)
    lmax = lmax_of(c.shape[0])
    floor = -tol * float(np.max(np.abs(np.atleast_1d(c[0])))) / np.sqrt(4 * np.pi)
    minimum = lambda s: reconstruction_minimum(apply_window(c, window(lmax, kind, s)))  # noqa: E731
    before = minimum(0.0)
    if before >= floor:
        return DeringResult(c.copy(), kind, 0.0, window(lmax, kind, 0.0), before, before)
    if np.min(c[0]) < 0:
        raise ValueError("the DC coefficient is negative: no window makes this non-negative")
    low, high = 0.0, 1e-3 if kind in ("gaussian", "laplacian") else 0.5
    while minimum(high) < floor:
        low, high = high, high * 2.0
        if high > 1e12:
            raise ValueError(f"no {kind} window makes these coefficients non-negative")
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if minimum(mid) < floor else (low, mid)
    factors = window(lmax, kind, high)
    result = apply_window(c, factors)
    return DeringResult(result, kind, high, factors, before, reconstruction_minimum(result))
