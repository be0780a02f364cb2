"""Per-row SH rotation by ZYZ angles against the Ivanic-Ruedenberg recursion."""

import numpy as np
import pytest

from shvis.sh import n_coeffs, rotate
from shvis.sh.batch_rotation import rotate_zyz, zyz_matrices
from shvis.sh.euler import axis_rotation


def _angles(n, seed=0):
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(-np.pi, np.pi, n)
    beta = rng.uniform(0, np.pi, n)
    gamma = rng.uniform(0, 2 * np.pi, n)
    beta[:4] = [0.0, np.pi, 1e-12, np.pi - 1e-12]  # gimbal lock: the angles define R here
    return alpha, beta, gamma


def test_matrices_are_the_product_of_axis_rotations():
    alpha, beta, gamma = _angles(20)
    expected = [
        axis_rotation("z", a) @ axis_rotation("y", b) @ axis_rotation("z", g)
        for a, b, g in zip(alpha, beta, gamma, strict=True)
    ]
    np.testing.assert_allclose(zyz_matrices(alpha, beta, gamma), expected, atol=1e-15)


@pytest.mark.parametrize("lmax", [1, 4, 9])
def test_each_row_equals_the_recursion(lmax):
    alpha, beta, gamma = _angles(40, seed=lmax)
    coeffs = np.random.default_rng(1).normal(size=(40, n_coeffs(lmax)))
    out = rotate_zyz(coeffs, alpha, beta, gamma)
    R = zyz_matrices(alpha, beta, gamma)
    expected = np.stack([rotate(c, r) for c, r in zip(coeffs, R, strict=True)])
    np.testing.assert_allclose(out, expected, atol=1e-12)


def test_band_zero_and_the_input_are_left_alone():
    coeffs = np.random.default_rng(2).normal(size=(5, 1))
    out = rotate_zyz(coeffs, *_angles(5))
    np.testing.assert_array_equal(out, coeffs)
    c4 = np.random.default_rng(3).normal(size=(5, 25))
    kept = c4.copy()
    rotate_zyz(c4, *_angles(5))
    np.testing.assert_array_equal(c4, kept)
