"""Convention adapters against the other libraries' own definitions."""

import numpy as np
import pytest
import sphericart

from shvis.sh import eval_basis, from_convention, n_coeffs, to_convention


def test_sphericart_coefficients_reconstruct_the_same_function():
    c = np.random.default_rng(0).normal(size=(n_coeffs(6), 3))
    d = np.random.default_rng(1).normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    theirs = sphericart.SphericalHarmonics(6).compute(d) @ to_convention(c, "sphericart")
    np.testing.assert_allclose(theirs, eval_basis(d, 6) @ c, atol=1e-12)
    np.testing.assert_allclose(from_convention(to_convention(c, "sphericart"), "sphericart"), c)


def three_js_basis(d):
    """three.js' SphericalHarmonics3.getBasisAt, written out from its formulas."""
    x, y, z = d.T
    k0 = 0.5 * np.sqrt(1 / np.pi)
    k1 = np.sqrt(3 / (4 * np.pi))
    k2 = 0.5 * np.sqrt(15 / np.pi)
    k20 = 0.25 * np.sqrt(5 / np.pi)
    return np.stack(
        [
            np.full_like(x, k0),
            k1 * y,
            k1 * z,
            k1 * x,
            k2 * x * y,
            k2 * y * z,
            k20 * (3 * z * z - 1),
            k2 * x * z,
            0.5 * k2 * (x * x - y * y),
        ],
        axis=1,
    )


def test_three_js_coefficients_reconstruct_the_same_function():
    c = np.random.default_rng(3).normal(size=(9, 3))
    d = np.random.default_rng(4).normal(size=(64, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    theirs = three_js_basis(d) @ to_convention(c, "three.js")
    np.testing.assert_allclose(theirs, eval_basis(d, 2) @ c, atol=1e-12)
    np.testing.assert_allclose(from_convention(to_convention(c, "three.js"), "three.js"), c)


def test_vtk_table_layout():
    c = np.random.default_rng(2).normal(size=(16, 3))
    table = to_convention(c, "vtk")
    assert table.shape == (3, 9)
    np.testing.assert_array_equal(from_convention(table, "vtk"), c[:9])
    with pytest.raises(ValueError, match="lmax >= 2"):
        to_convention(np.ones((4, 3)), "vtk")
    with pytest.raises(ValueError, match=r"\(C, 9\)"):
        from_convention(np.ones((3, 8)), "vtk")


def test_unknown_convention():
    with pytest.raises(ValueError, match="unknown convention"):
        to_convention(np.ones(4), "matlab")
