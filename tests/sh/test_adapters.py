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


def test_three_js_band_one_is_plus_y_z_x():
    """three.js' basis: 0.488603 * (y, z, x) for indices 1, 2, 3 (no phase)."""
    c = np.zeros(9)
    c[1] = 1.0  # ours: Y_1-1 = -0.4886 y
    assert to_convention(c, "three.js")[1] == -1.0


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
