"""Zonal harmonics: the clamped cosine, convolution (Funk-Hecke) and rotation to an axis.

A zonal function about +Z is given by its coefficients ``zh[l]`` of ``Y_l0`` (shape
(lmax + 1,)). Convolving ``f`` with it scales each band: ``(f * h)_lm = sqrt(4 pi /
(2l+1)) zh_l f_lm``; the same function turned to point along ``axis`` has coefficients
``sqrt(4 pi / (2l+1)) zh_l Y_lm(axis)``.
"""

from __future__ import annotations

from math import lgamma, log

import numpy as np

from shvis.sh.basis import eval_basis
from shvis.sh.conventions import check_coeffs, check_lmax, lmax_of


def clamped_cosine_zh(lmax: int) -> np.ndarray:
    """Zonal coefficients of ``max(0, cos theta)``, closed form for any band: (lmax + 1,).

    ``z_0 = sqrt(pi) / 2``, ``z_1 = sqrt(pi / 3)``, ``z_l = 0`` for odd ``l > 1`` and, for
    even ``l >= 2`` (Ramamoorthi & Hanrahan 2001, eq. 8, in log-gamma form so no factorial
    overflows)::

        z_l = (-1)^(l/2 + 1) 2 pi sqrt((2l+1) / (4 pi)) (l-2)! / (2^l (l/2 - 1)! (l/2 + 1)!)

    Convolved with radiance it gives irradiance: ``A_l = sqrt(4 pi / (2l+1)) z_l`` is
    ``pi, 2 pi / 3, pi / 4, 0, -pi / 24, ...``.
    """
    lmax = check_lmax(lmax)
    zh = np.zeros(lmax + 1)
    zh[0] = np.sqrt(np.pi) / 2.0
    if lmax >= 1:
        zh[1] = np.sqrt(np.pi / 3.0)
    for l in range(2, lmax + 1, 2):
        log_ratio = lgamma(l - 1) - l * log(2.0) - lgamma(l / 2) - lgamma(l / 2 + 2)
        sign = (-1.0) ** (l // 2 + 1)
        zh[l] = sign * 2.0 * np.pi * np.sqrt((2 * l + 1) / (4 * np.pi)) * np.exp(log_ratio)
    return zh


def band_factors(zh: np.ndarray) -> np.ndarray:
    """Funk-Hecke factors ``sqrt(4 pi / (2l+1)) zh_l`` expanded to all ``(lmax + 1)^2`` slots."""
    zh = np.asarray(zh, dtype=np.float64)
    if zh.ndim != 1:
        raise ValueError(f"zh must have shape (lmax + 1,), got {zh.shape}")
    l = np.arange(len(zh))
    return np.repeat(np.sqrt(4.0 * np.pi / (2 * l + 1)) * zh, 2 * l + 1)


def convolve_zonal(coeffs: np.ndarray, zh: np.ndarray) -> np.ndarray:
    """Convolution of (n,) or (n, C) coefficients with a zonal kernel; bands beyond zh drop."""
    c = check_coeffs(coeffs)
    lmax = min(lmax_of(c.shape[0]), len(zh) - 1)
    n = (lmax + 1) ** 2
    f = band_factors(np.asarray(zh)[: lmax + 1])
    return c[:n] * (f if c.ndim == 1 else f[:, None])


def rotate_zonal(zh: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Coefficients of the zonal function turned from +Z to ``axis``.

    ``axis`` (3,) gives (n,); (N, 3) gives (N, n) -- one row per axis, e.g. per normal.
    """
    zh = np.asarray(zh, dtype=np.float64)
    lmax = check_lmax(len(zh) - 1, "len(zh) - 1")
    single = np.ndim(axis) == 1
    basis = eval_basis(axis, lmax)
    out = basis * band_factors(zh)[None, :]
    return out[0] if single else out
