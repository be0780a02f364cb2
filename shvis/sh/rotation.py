"""Rotation of SH coefficients by the Ivanic-Ruedenberg recursion.

Ivanic & Ruedenberg, "Rotation matrices for real spherical harmonics. Direct determination
by recursion", J. Phys. Chem. 100 (1996) 6342, with the corrections of J. Phys. Chem. A 102
(1998) 9099 (thesis 1.3.2). Band ``l``'s block ``M^l`` ((2l+1) x (2l+1), rows and columns
ordered ``m = -l .. l``) is built from ``M^{l-1}`` and the band-1 block::

    M^l_mn = u_mn U_mn + v_mn V_mn + w_mn W_mn

with the errata-corrected ``u, v, w`` and ``P`` functions (Table 2 of the 1998 erratum).
The recursion is written per band as three small matrix products (the ``P_i`` functions
for all ``(a, b)`` at once) plus row gathers, so each band costs a handful of numpy calls.

Convention (see :mod:`shvis.sh.conventions`): ``rotate(c, R)`` gives the coefficients of
``g(w) = f(R^T w)``. Band 1 of the shvis basis is ``(Y_1-1, Y_10, Y_11) = k (-y, z, -x)``;
the recursion runs in the phase-free basis ``(y, z, x)`` whose band-1 block is
``P R P^T``, and the result is conjugated by the Condon-Shortley signs ``(-1)^m``
(``m >= 0``) / ``(-1)^|m|`` per band at the end.
"""

from __future__ import annotations

import functools

import numpy as np

from shvis.sh.conventions import check_coeffs, check_lmax, check_rotation, lmax_of, n_coeffs

#: Permutation from (x, y, z) to the band-1 order (m = -1, 0, 1) ~ (y, z, x).
_BAND1_ORDER = [1, 2, 0]


def rotation_blocks(R: np.ndarray, lmax: int) -> list[np.ndarray]:
    """Per-band rotation blocks ``[M^0, M^1, ..., M^lmax]`` for the rotation ``R``.

    Parameters
    ----------
    R : (3, 3) array_like
        Proper rotation (orthonormal, det +1), world frame; checked.
    lmax : int
        Highest band.

    Returns
    -------
    list of (2l+1, 2l+1) float64 arrays, orthogonal with det +1; ``c'_l = M^l c_l``
    rotates band ``l`` of a coefficient vector so that ``g(w) = f(R^T w)``.
    """
    R = check_rotation(R)
    lmax = check_lmax(lmax)
    r1 = R[np.ix_(_BAND1_ORDER, _BAND1_ORDER)]
    blocks = [np.ones((1, 1)), r1]
    for l in range(2, lmax + 1):
        blocks.append(_next_block(r1, blocks[-1], l))
    signs = [_cs_signs(l) for l in range(lmax + 1)]
    return [s[:, None] * b * s[None, :] for s, b in zip(signs, blocks[: lmax + 1], strict=True)]


def _next_block(r1: np.ndarray, prev: np.ndarray, l: int) -> np.ndarray:
    """``M^l`` from ``M^{l-1}`` (phase-free basis), vectorised over all (m, n)."""
    t = _tables(l)
    # prev padded with one zero row each side: rows a = -l .. l, columns b' = -(l-1) .. l-1.
    padded = np.zeros((2 * l + 1, 2 * l - 1))
    padded[1:-1] = prev
    # P_i[a, n] for i = -1, 0, 1 (Ivanic-Ruedenberg's P function), as padded @ B_i.
    p = [
        padded @ (r1[i + 1, 0] * t.b_minus + r1[i + 1, 1] * t.b_zero + r1[i + 1, 2] * t.b_plus)
        for i in (-1, 0, 1)
    ]
    p_minus, p_zero, p_plus = p
    return (
        t.u * p_zero
        + t.v * (t.v1[:, None] * p_plus[t.v1_rows] + t.v2[:, None] * p_minus[t.v2_rows])
        + t.w * (t.w1[:, None] * p_plus[t.w1_rows] + t.w2[:, None] * p_minus[t.w2_rows])
    )


class _BandTables:
    """Constant tables of band ``l``: u, v, w, the P-function column maps and row gathers."""

    def __init__(self, l: int) -> None:
        m = np.arange(-l, l + 1)
        mm, nn = np.meshgrid(m, m, indexing="ij")
        d = (mm == 0).astype(float)
        denom = np.where(np.abs(nn) < l, (l + nn) * (l - nn), 2 * l * (2 * l - 1)).astype(float)
        am = np.abs(mm)
        self.u = np.sqrt((l + mm) * (l - mm) / denom)
        self.v = 0.5 * np.sqrt((1 + d) * (l + am - 1) * (l + am) / denom) * (1 - 2 * d)
        self.w = -0.5 * np.sqrt(np.clip((l - am - 1) * (l - am), 0, None) / denom) * (1 - d)

        # Column maps: P_i[a, b] = sum_b' prev[a, b'] B_i[b', b]; split by the band-1 entry
        # r1[i, -1], r1[i, 0], r1[i, 1] that multiplies each term.
        size_prev, size = 2 * l - 1, 2 * l + 1
        self.b_zero = np.zeros((size_prev, size))
        self.b_plus = np.zeros((size_prev, size))
        self.b_minus = np.zeros((size_prev, size))
        inner = np.arange(size_prev)
        self.b_zero[inner, inner + 1] = 1.0  # |b| < l: r1[i, 0] prev[a, b]
        top, bottom = size_prev - 1, 0  # columns b' = l-1 and -(l-1)
        self.b_plus[top, size - 1] = 1.0  # b = l:  r1[i,1] prev[a, l-1] - r1[i,-1] prev[a,-l+1]
        self.b_minus[bottom, size - 1] = -1.0
        self.b_plus[bottom, 0] = 1.0  # b = -l: r1[i,1] prev[a,-l+1] + r1[i,-1] prev[a, l-1]
        self.b_minus[top, 0] = 1.0

        # Row gathers into P_1 / P_-1 (padded rows: a -> a + l); V and W of the erratum.
        row = lambda a: np.clip(a, -l, l) + l  # noqa: E731 - out-of-range rows have zero weight
        pos, zero = m > 0, m == 0
        d1 = (m == 1).astype(float)
        dm1 = (m == -1).astype(float)
        self.v1 = np.where(zero, 1.0, np.where(pos, np.sqrt(1 + d1), 1 - dm1))
        self.v1_rows = row(np.where(zero, 1, np.where(pos, m - 1, m + 1)))
        self.v2 = np.where(zero, 1.0, np.where(pos, -(1 - d1), np.sqrt(1 + dm1)))
        self.v2_rows = row(np.where(zero, -1, np.where(pos, -m + 1, -m - 1)))
        self.w1 = np.where(zero, 0.0, 1.0)
        self.w1_rows = row(np.where(pos, m + 1, m - 1))
        self.w2 = np.where(zero, 0.0, np.where(pos, 1.0, -1.0))
        self.w2_rows = row(np.where(pos, -m - 1, -m + 1))
        self.w = np.where(np.isfinite(self.w), self.w, 0.0)


@functools.cache
def _tables(l: int) -> _BandTables:
    return _BandTables(l)


@functools.cache
def _cs_signs(l: int) -> np.ndarray:
    """Condon-Shortley signs ``(-1)^|m|`` of band ``l``, ordered m = -l .. l."""
    return (-1.0) ** np.abs(np.arange(-l, l + 1))


def rotate(coeffs: np.ndarray, R: np.ndarray, blocks: list[np.ndarray] | None = None) -> np.ndarray:
    """Coefficients of ``g(w) = f(R^T w)`` from those of ``f``, band by band.

    Parameters
    ----------
    coeffs : (n,) or (n, C) array_like
        SH coefficients, ``n = (lmax + 1)^2``.
    R : (3, 3) array_like
        Proper rotation; ignored when ``blocks`` (from :func:`rotation_blocks`) is given.
    blocks : list of arrays, optional
        Precomputed blocks covering at least the bands of ``coeffs``.
    """
    c = check_coeffs(coeffs)
    lmax = lmax_of(c.shape[0])
    if blocks is None:
        blocks = rotation_blocks(R, lmax)
    elif len(blocks) < lmax + 1:
        raise ValueError(f"blocks cover bands 0..{len(blocks) - 1}, coeffs need 0..{lmax}")
    out = np.empty_like(c)
    for l in range(lmax + 1):
        band = slice(l * l, (l + 1) ** 2)
        out[band] = blocks[l] @ c[band]
    return out


def rotation_matrix(R: np.ndarray, lmax: int) -> np.ndarray:
    """Dense block-diagonal (n, n) SH rotation matrix, for display (sparsity panel) only."""
    n = n_coeffs(lmax)
    dense = np.zeros((n, n))
    for l, block in enumerate(rotation_blocks(R, lmax)):
        dense[l * l : (l + 1) ** 2, l * l : (l + 1) ** 2] = block
    return dense
