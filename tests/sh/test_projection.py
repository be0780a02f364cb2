"""Projection and reconstruction against known SH sums and closed-form integrals."""

import numpy as np
import pytest

from shvis.sh import eval_basis, gauss_legendre, n_coeffs, project, project_function, reconstruct


def test_projection_recovers_a_known_sum_exactly():
    lmax = 8
    c = np.random.default_rng(0).normal(size=(n_coeffs(lmax), 3))
    f = lambda d: eval_basis(d, lmax) @ c  # noqa: E731
    np.testing.assert_allclose(project_function(f, lmax), c, atol=1e-12)


def test_lower_band_projection_of_a_higher_band_function():
    c = np.random.default_rng(1).normal(size=n_coeffs(6))
    dirs, w = gauss_legendre(6)
    got = project(eval_basis(dirs, 6) @ c, dirs, w, 3)
    np.testing.assert_allclose(got, c[: n_coeffs(3)], atol=1e-12)


def test_reconstruct_is_the_sum():
    c = np.arange(9, dtype=float)
    d = np.array([[0.0, 0.0, 1.0]])
    np.testing.assert_allclose(reconstruct(c, d), eval_basis(d, 2) @ c)


def test_monte_carlo_within_its_error_bar():
    """Y_00 coefficient of exp(z) is sqrt(4 pi) sinh(1); MC stderr from the sample variance."""
    n = 20_000
    got = project_function(lambda d: np.exp(d[:, 2]), 0, method="uniform", n=n, seed=3)[0]
    exact = np.sqrt(4 * np.pi) * np.sinh(1.0)
    d = np.random.default_rng(9).normal(size=(200_000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    sigma = np.std(4 * np.pi * np.exp(d[:, 2]) / np.sqrt(4 * np.pi)) / np.sqrt(n)
    assert abs(got - exact) < 4 * sigma


def test_shape_mismatch():
    dirs, w = gauss_legendre(2)
    with pytest.raises(ValueError, match="first dimension"):
        project(np.ones(len(dirs) + 1), dirs, w, 2)
    with pytest.raises(ValueError, match=r"\(lmax \+ 1\)\^2"):
        reconstruct(np.ones(5), dirs)
