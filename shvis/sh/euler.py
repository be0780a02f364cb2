"""Reference SH rotation through ZYZ Euler angles, independent of the Ivanic-Ruedenberg code.

``R = Rz(alpha) Ry(beta) Rz(gamma)`` and the SH rotation is the product of its factors'
blocks (rotations compose: ``M(AB) = M(A) M(B)``). Rotations about +Z have the closed form
of :func:`z_rotation_block`; the rotation about +Y is ``Rx(-90) Rz(beta) Rx(90)``, whose
fixed ``Rx(+-90)`` blocks come from exact Gauss-Legendre quadrature of the rotated basis.

This is the classic zxzxz method and it is exact -- but the angles are not: at gimbal lock
(``beta`` near 0 or pi) ``alpha`` and ``gamma`` are ill-conditioned functions of ``R``
(their error grows like noise / sin(beta)), and at ``beta = 0`` exactly only ``alpha +
gamma`` is defined. :func:`euler_zyz` uses the textbook formulas and shows that failure;
the recursion in :mod:`shvis.sh.rotation` works on ``R`` directly and does not suffer it.
"""

from __future__ import annotations

import functools

import numpy as np

from shvis.sh.basis import eval_basis
from shvis.sh.conventions import check_lmax, check_rotation
from shvis.sh.sampling import gauss_legendre


def axis_rotation(axis: str, angle: float) -> np.ndarray:
    """Right-handed rotation by ``angle`` (radians) about ``"x"``, ``"y"`` or ``"z"``."""
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    raise ValueError(f"axis must be 'x', 'y' or 'z', got {axis!r}")


def euler_yaw_pitch_roll(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """``Ry(yaw) Rx(pitch) Rz(roll)`` from degrees (Y-up yaw): the GUI's and CLI's angles."""
    return (
        axis_rotation("y", np.radians(yaw))
        @ axis_rotation("x", np.radians(pitch))
        @ axis_rotation("z", np.radians(roll))
    )


def euler_zyz(R: np.ndarray) -> tuple[float, float, float]:
    """Textbook ZYZ angles ``(alpha, beta, gamma)`` of ``R = Rz(a) Ry(b) Rz(g)``, radians.

    ``beta = arccos(R22)``, ``alpha = atan2(R12, R02)``, ``gamma = atan2(R21, -R20)``:
    ill-conditioned near ``beta = 0, pi`` (see the module docstring).
    """
    R = check_rotation(R)
    beta = float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))
    alpha = float(np.arctan2(R[1, 2], R[0, 2]))
    gamma = float(np.arctan2(R[2, 1], -R[2, 0]))
    return alpha, beta, gamma


def z_rotation_block(l: int, angle: float) -> np.ndarray:
    """Closed-form block of band ``l`` for a rotation by ``angle`` about +Z.

    ``f = a cos(m phi) + b sin(m phi)`` turns into ``f(phi - angle)``, so
    ``c'_m = cos(m angle) c_m - sin(m angle) c_-m`` and
    ``c'_-m = sin(m angle) c_m + cos(m angle) c_-m``.
    """
    block = np.zeros((2 * l + 1, 2 * l + 1))
    block[l, l] = 1.0
    for m in range(1, l + 1):
        c, s = np.cos(m * angle), np.sin(m * angle)
        p, n = l + m, l - m
        block[p, p], block[p, n] = c, -s
        block[n, p], block[n, n] = s, c
    return block


def rotation_blocks_quadrature(R: np.ndarray, lmax: int) -> list[np.ndarray]:
    """Blocks of ``R`` by exact Gauss-Legendre quadrature (a test and benchmark oracle).

    Column j holds the coefficients of ``Y_j(R^T w)``; independent of both the recursion
    and the Euler angles.
    """
    dirs, weights = gauss_legendre(lmax)
    basis = eval_basis(dirs, lmax)
    turned = eval_basis(dirs @ check_rotation(R), lmax)  # row k: Y(R^T d_k)
    dense = basis.T @ (weights[:, None] * turned)
    return [dense[l * l : (l + 1) ** 2, l * l : (l + 1) ** 2].copy() for l in range(lmax + 1)]


@functools.lru_cache(maxsize=8)
def x90_blocks(lmax: int) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Blocks of ``Rx(+90)`` and ``Rx(-90)``, by quadrature, cached per lmax."""
    return tuple(
        tuple(rotation_blocks_quadrature(axis_rotation("x", angle), lmax))
        for angle in (np.pi / 2, -np.pi / 2)
    )


def rotation_blocks_euler(alpha: float, beta: float, gamma: float, lmax: int) -> list[np.ndarray]:
    """Blocks of ``Rz(alpha) Ry(beta) Rz(gamma)`` as ``Z(a) X(-90) Z(b) X(90) Z(g)``."""
    lmax = check_lmax(lmax)
    xp, xm = x90_blocks(lmax)
    return [
        z_rotation_block(l, alpha)
        @ xm[l]
        @ z_rotation_block(l, beta)
        @ xp[l]
        @ z_rotation_block(l, gamma)
        for l in range(lmax + 1)
    ]


def rotation_blocks_from_euler_angles(R: np.ndarray, lmax: int) -> list[np.ndarray]:
    """The whole reference path: textbook angles of ``R``, then :func:`rotation_blocks_euler`."""
    return rotation_blocks_euler(*euler_zyz(R), lmax)
