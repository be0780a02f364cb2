"""Rotating many coefficient vectors at once, each by its own rotation.

The bake turns one local result per vertex into the world frame (thesis 1.3.2 applied per
vertex): vertex ``v``'s rotation is ``R_v = Rz(alpha_v) Ry(beta_v) Rz(gamma_v)``, built from
the angles (never the other way round, so there is no ill-conditioned angle extraction and
no gimbal lock). Its SH rotation is the zxzxz product ``Z(alpha) X(-90) Z(beta) X(90)
Z(gamma)`` of :mod:`shvis.sh.euler`: the ``Z`` factors are closed-form cos/sin mixes of
``m`` with ``-m`` (elementwise over all vertices), the ``X(+-90)`` factors one fixed
block-diagonal matrix each (one BLAS product over all vertices). Convention as
:func:`shvis.sh.rotation.rotate`: the result holds the coefficients of ``g(w) = f(R^T w)``.
"""

from __future__ import annotations

import numpy as np

from shvis.sh.conventions import check_lmax, lmax_of
from shvis.sh.euler import x90_blocks


def zyz_matrices(alpha: np.ndarray, beta: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """``Rz(alpha) Ry(beta) Rz(gamma)`` for arrays of angles (radians): (N, 3, 3) float64."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    out = np.empty((len(ca), 3, 3))
    out[:, 0, 0] = ca * cb * cg - sa * sg
    out[:, 0, 1] = -ca * cb * sg - sa * cg
    out[:, 0, 2] = ca * sb
    out[:, 1, 0] = sa * cb * cg + ca * sg
    out[:, 1, 1] = -sa * cb * sg + ca * cg
    out[:, 1, 2] = sa * sb
    out[:, 2, 0] = -sb * cg
    out[:, 2, 1] = sb * sg
    out[:, 2, 2] = cb
    return out


def _multiples(angle: np.ndarray, lmax: int) -> tuple[np.ndarray, np.ndarray]:
    """``cos(m angle)``, ``sin(m angle)`` for m = 1..lmax, each (lmax, N).

    Two trig calls per angle; the rest by the angle-addition recurrence.
    """
    cos, sin = np.empty((lmax, len(angle))), np.empty((lmax, len(angle)))
    cos[0], sin[0] = np.cos(angle), np.sin(angle)
    for m in range(1, lmax):
        cos[m] = cos[m - 1] * cos[0] - sin[m - 1] * sin[0]
        sin[m] = sin[m - 1] * cos[0] + cos[m - 1] * sin[0]
    return cos, sin


def _rotate_z(c: np.ndarray, angle: np.ndarray, lmax: int) -> None:
    """In place on ``c`` ((lmax+1)^2, N): column v turned by ``angle[v]`` about +Z.

    ``c'_m = cos(m a) c_m - sin(m a) c_-m``, ``c'_-m = sin(m a) c_m + cos(m a) c_-m``; in
    band ``l`` the orders ``m = 1..l`` are the rows after ``m = 0``, ``-1..-l`` the rows
    before it, reversed.
    """
    cos, sin = _multiples(angle, lmax)
    for l in range(1, lmax + 1):
        centre = l * (l + 1)
        plus = c[centre + 1 : centre + l + 1]
        minus = c[centre - 1 : l * l - 1 : -1]
        a, b = plus.copy(), minus.copy()
        cl, sl = cos[:l], sin[:l]
        np.multiply(cl, a, out=plus)
        plus -= sl * b
        np.multiply(sl, a, out=minus)
        minus += cl * b


def _rotate_x(c: np.ndarray, blocks: tuple[np.ndarray, ...]) -> None:
    """In place on ``c`` ((lmax+1)^2, N): every band times its fixed ``Rx(+-90)`` block."""
    for l, block in enumerate(blocks[1:], start=1):
        band = c[l * l : (l + 1) ** 2]
        band[...] = block @ band


def rotate_zyz(
    coeffs: np.ndarray, alpha: np.ndarray, beta: np.ndarray, gamma: np.ndarray
) -> np.ndarray:
    """Rows of ``coeffs`` (N, (lmax+1)^2) each rotated by ``Rz(alpha) Ry(beta) Rz(gamma)``.

    Angles (N,) in radians. Returns a new float64 array: row ``v`` equals
    ``rotate(coeffs[v], zyz_matrices(alpha, beta, gamma)[v])`` (to 1e-13; tested against
    the Ivanic-Ruedenberg recursion). Cost per row: three closed-form z turns and two
    (n x n) products -- a few microseconds at lmax 4.
    """
    coeffs = np.asarray(coeffs)
    lmax = check_lmax(lmax_of(coeffs.shape[-1]))
    c = np.array(coeffs.T, dtype=np.float64, order="C")  # (n, N): each coefficient contiguous
    if lmax > 0:
        xp, xm = x90_blocks(lmax)
        _rotate_z(c, np.asarray(gamma, float), lmax)
        _rotate_x(c, xp)
        _rotate_z(c, np.asarray(beta, float), lmax)
        _rotate_x(c, xm)
        _rotate_z(c, np.asarray(alpha, float), lmax)
    return c.T
