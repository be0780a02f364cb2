"""Evaluation of the real SH basis on Cartesian unit vectors.

``eval_basis`` uses the fully normalised associated-Legendre recurrence written directly on
the output rows: with ``C_m + i S_m = (x + i y)^m`` (``= sin^m(theta) e^{i m phi}``) the
seeds are ``Y_mm = sqrt(2) Qbar_mm C_m`` and ``Y_m,-m = sqrt(2) Qbar_mm S_m`` with the
constant ``Qbar_mm = (-1)^m sqrt((2m+1)!! / (4 pi (2m)!!))``, and every higher band follows
from the three-term recurrence in ``z``::

    Y_{m+1,m} = sqrt(2m + 3) z Y_mm
    Y_{l,m}   = a_lm (z Y_{l-1,m} - b_lm Y_{l-2,m}),
    a_lm = sqrt((4 l^2 - 1) / (l^2 - m^2)),  b_lm = sqrt(((l-1)^2 - m^2) / (4 (l-1)^2 - 1))

No factorial, no trigonometric call, no division by ``sin(theta)``: accurate at the poles
and to bands in the thousands. ``eval_basis_factorial`` is the thesis' form (eq. 1.14,
1.16-1.18) with float factorials, kept to show where it breaks (l near 85).
"""

from __future__ import annotations

import functools
import math
from typing import Literal

import numpy as np
import sphericart

from shvis.sh.conventions import check_dirs, check_lmax, index, n_coeffs

#: Directions per chunk; keeps the recurrence's working rows in cache.
CHUNK = 1 << 14

#: sphericart 2.0.4 agrees with the recurrence to 3e-13 up to l = 85 and is wrong by O(1)
#: from l = 90 on (measured; see tests/sh/test_basis.py). ``engine="auto"`` stays below.
SPHERICART_MAX_LMAX = 80

Engine = Literal["auto", "recurrence", "sphericart"]


def _recurrence_constants(lmax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeds ``sqrt(2) Qbar_mm`` (m=0: ``Qbar_00``) and the ``a_lm``, ``a_lm b_lm`` tables."""
    seed = np.empty(lmax + 1)
    seed[0] = np.sqrt(1.0 / (4.0 * np.pi))
    q = seed[0]
    for m in range(1, lmax + 1):
        q *= -np.sqrt((2.0 * m + 1.0) / (2.0 * m))  # Qbar_mm from Qbar_{m-1,m-1}
        seed[m] = np.sqrt(2.0) * q
    ll, mm = np.meshgrid(
        np.arange(lmax + 1, dtype=float), np.arange(lmax + 1, dtype=float), indexing="ij"
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.sqrt((4.0 * ll**2 - 1.0) / (ll**2 - mm**2))
        b = np.sqrt(((ll - 1.0) ** 2 - mm**2) / (4.0 * (ll - 1.0) ** 2 - 1.0))
    return seed, a, a * b


def eval_basis(
    dirs: np.ndarray, lmax: int, dtype: type = np.float64, engine: Engine = "auto"
) -> np.ndarray:
    """Real SH basis ``Y_i(dirs)`` for all ``i < (lmax+1)^2``.

    Parameters
    ----------
    dirs : (N, 3) array_like, float
        Directions, world frame; normalised here (zero, NaN, Inf rows raise ``ValueError``).
    lmax : int
        Highest band, ``0 <= lmax <= MAX_LMAX``.
    dtype : numpy float type, default float64
        Precision of the recurrence and of the result (float32 loses digits with l).
    engine : {"auto", "recurrence", "sphericart"}, default "auto"
        ``"recurrence"``: the numpy recurrence of this module (any lmax).
        ``"sphericart"``: sphericart's C++ kernel behind the sign adapter (it omits the
        Condon-Shortley phase; evaluating it at ``(-x, -y, z)`` multiplies every order by
        ``(-1)^|m|`` and so restores it at no cost). ``"auto"`` takes sphericart up to
        ``SPHERICART_MAX_LMAX`` (1.4-2x faster here, see the README) and the recurrence above.

    Returns
    -------
    (N, (lmax+1)^2) ndarray of ``dtype``
        Column ``index(l, m)`` holds ``Y_lm``.

    Examples
    --------
    >>> import numpy as np
    >>> Y = eval_basis(np.array([[1.0, 0.0, 0.0]]), 1)
    >>> bool(np.isclose(Y[0, 3], -np.sqrt(3 / (4 * np.pi))))
    True
    """
    lmax = check_lmax(lmax)
    d = check_dirs(dirs)
    if engine not in ("auto", "recurrence", "sphericart"):
        raise ValueError(f"engine must be 'auto', 'recurrence' or 'sphericart', got {engine!r}")
    if engine == "sphericart" or (engine == "auto" and lmax <= SPHERICART_MAX_LMAX):
        # (-x, -y, z) with plain ufuncs: a BLAS product here leaves OpenBLAS threads
        # spinning against sphericart's OpenMP threads (measured: 2x slower).
        flipped = np.array(d, dtype=dtype, order="C")
        np.negative(flipped[:, :2], out=flipped[:, :2])
        return _sphericart(lmax).compute(flipped)
    return _eval_recurrence(d, lmax, dtype)


@functools.lru_cache(maxsize=16)
def _sphericart(lmax: int) -> sphericart.SphericalHarmonics:
    """One sphericart calculator per band limit (construction allocates its tables)."""
    return sphericart.SphericalHarmonics(lmax)


def _eval_recurrence(d: np.ndarray, lmax: int, dtype: type) -> np.ndarray:
    """The recurrence of the module docstring over chunks; Fortran-ordered (N, n) result."""
    n = n_coeffs(lmax)
    out = np.empty((n, d.shape[0]), dtype=dtype)
    seed, a, ab = (t.astype(dtype) for t in _recurrence_constants(lmax))
    sqrt3 = np.sqrt(np.arange(2 * lmax + 4, dtype=np.float64)).astype(dtype)
    for start in range(0, d.shape[0], CHUNK):
        stop = min(start + CHUNK, d.shape[0])
        _fill_chunk(out[:, start:stop], d[start:stop].astype(dtype), lmax, seed, a, ab, sqrt3)
    return out.T


def _fill_chunk(out, d, lmax, seed, a, ab, sqrt_table) -> None:
    """Run the recurrence for one chunk of directions into ``out`` (shape (n, chunk))."""
    x, y, z = d[:, 0].copy(), d[:, 1].copy(), d[:, 2].copy()
    tmp = np.empty_like(z)
    c = np.ones_like(z)  # C_m = Re (x + i y)^m
    s = np.zeros_like(z)  # S_m = Im (x + i y)^m
    for m in range(lmax + 1):
        if m > 0:
            c, s = c * x - s * y, c * y + s * x
        for sign, trig in ((1, c), (-1, s)) if m > 0 else ((1, c),):
            mm = sign * m
            i0 = index(m, mm)
            np.multiply(trig, seed[m], out=out[i0])
            if m == lmax:
                continue
            i1 = index(m + 1, mm)
            np.multiply(out[i0], z, out=out[i1])
            out[i1] *= sqrt_table[2 * m + 3]
            prev2, prev1 = i0, i1
            for l in range(m + 2, lmax + 1):
                i = index(l, mm)
                np.multiply(out[prev1], z, out=out[i])
                out[i] *= a[l, m]
                np.multiply(out[prev2], ab[l, m], out=tmp)
                out[i] -= tmp
                prev2, prev1 = prev1, i


def eval_basis_factorial(dirs: np.ndarray, lmax: int) -> np.ndarray:
    """The thesis' evaluation (eq. 1.13-1.18): float factorials and unnormalised Legendre.

    ``K_lm = sqrt((2l+1)(l-|m|)! / (4 pi (l+|m|)!))`` with float64 factorials and
    ``P_mm = (-1)^m (2m-1)!! (1-x^2)^(m/2)``. Correct for small l; ``(l+|m|)!`` passes
    float64's range at ``l + |m| = 171``, so from about l = 85 the sectoral terms turn into
    ``0 * inf`` or ``inf / inf`` = NaN. Kept as the failure reference for tests and charts.
    """
    lmax = check_lmax(lmax)
    d = check_dirs(dirs)
    x = d[:, 2]
    phi = np.arctan2(d[:, 1], d[:, 0])
    out = np.empty((d.shape[0], n_coeffs(lmax)))
    with np.errstate(all="ignore"):
        for m in range(lmax + 1):
            pmm = (-1.0) ** m * float(_double_factorial(2 * m - 1)) * (1 - x * x) ** (m / 2)
            p = {m: pmm}
            if m + 1 <= lmax:
                p[m + 1] = x * (2 * m + 1) * pmm
            for l in range(m + 2, lmax + 1):
                p[l] = (x * (2 * l - 1) * p[l - 1] - (l + m - 1) * p[l - 2]) / (l - m)
            for l in range(m, lmax + 1):
                k = np.sqrt(
                    (2 * l + 1) * _float_factorial(l - m) / (4 * np.pi * _float_factorial(l + m))
                )
                if m == 0:
                    out[:, index(l, 0)] = k * p[l]
                else:
                    out[:, index(l, m)] = np.sqrt(2) * k * np.cos(m * phi) * p[l]
                    out[:, index(l, -m)] = np.sqrt(2) * k * np.sin(m * phi) * p[l]
    return out


def _float_factorial(k: int) -> float:
    """``k!`` in float64, as a C implementation computes it (inf past 170!)."""
    try:
        return float(math.factorial(k))
    except OverflowError:
        return math.inf


def _double_factorial(k: int) -> float:
    """``k!!`` in float64 (1 for k <= 0), inf once it leaves the float range."""
    result = 1.0
    for j in range(k, 0, -2):
        result *= j
    return result
