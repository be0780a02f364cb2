"""Zonal harmonics: clamped cosine against numerical integration and known constants."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import eval_legendre

from shvis.sh import (
    clamped_cosine_zh,
    convolve_zonal,
    eval_basis,
    gauss_legendre,
    project,
    rotate,
    rotate_zonal,
)
from shvis.sh.sampling import random_rotation
from shvis.sh.zonal import band_factors


def test_clamped_cosine_against_quadrature():
    zh = clamped_cosine_zh(30)
    for l in range(31):
        ref = (
            2
            * np.pi
            * np.sqrt((2 * l + 1) / (4 * np.pi))
            * quad(lambda t, l=l: eval_legendre(l, t) * t, 0, 1, limit=200, epsabs=1e-14)[0]
        )
        assert zh[l] == pytest.approx(ref, abs=1e-12)


@pytest.mark.parametrize("lmax", [0, 1, 2, 5])
def test_short_and_odd_band_limits_against_the_closed_form(lmax):
    # z_0 = sqrt(pi) / 2, z_1 = sqrt(pi / 3), z_2 = sqrt(5 pi) / 8, odd l > 1 vanish
    # (Ramamoorthi & Hanrahan 2001); every l = 0 .. lmax, whatever its parity
    closed = [np.sqrt(np.pi) / 2, np.sqrt(np.pi / 3), np.sqrt(5 * np.pi) / 8, 0.0, None, 0.0]
    zh = clamped_cosine_zh(lmax)
    assert zh.shape == (lmax + 1,)
    for l in range(lmax + 1):
        if closed[l] is not None:
            assert zh[l] == pytest.approx(closed[l], abs=1e-15)
    np.testing.assert_allclose(zh, clamped_cosine_zh(30)[: lmax + 1], atol=1e-15)


def test_bad_kernels_are_named():
    with pytest.raises(ValueError, match=r"zh must have shape \(lmax \+ 1,\)"):
        band_factors(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"len\(zh\) - 1 must be in"):
        rotate_zonal(np.zeros(0), np.array([0.0, 0.0, 1.0]))


def test_irradiance_factors():
    """A_l = pi, 2 pi / 3, pi / 4, 0, -pi / 24 (Ramamoorthi & Hanrahan 2001)."""
    f = band_factors(clamped_cosine_zh(4))
    np.testing.assert_allclose(
        f[[0, 1, 4, 9, 16]], [np.pi, 2 * np.pi / 3, np.pi / 4, 0, -np.pi / 24], atol=1e-15
    )


def test_any_band_is_finite_and_decays():
    zh = clamped_cosine_zh(1000)
    assert np.all(np.isfinite(zh))
    even = np.abs(zh[2::2])
    assert np.all(np.diff(even[5:]) < 0)


def test_convolving_constant_radiance_gives_pi():
    c = np.zeros(9)
    c[0] = np.sqrt(4 * np.pi)  # L = 1
    e = convolve_zonal(c, clamped_cosine_zh(2))
    assert e[0] * np.sqrt(1 / (4 * np.pi)) == pytest.approx(np.pi)


@pytest.mark.parametrize("kernel_lmax", [1, 3, 5])
def test_convolution_scales_each_band_and_drops_the_bands_beyond_the_kernel(kernel_lmax):
    # oracle: Funk-Hecke with the closed-form A_l = pi, 2 pi / 3, pi / 4, 0 of the clamped
    # cosine, written out per coefficient; a light of lmax 3 in three channels
    a = [np.pi, 2 * np.pi / 3, np.pi / 4, 0.0, -np.pi / 24, 0.0]
    c = np.random.default_rng(4).normal(size=(16, 3))
    lmax = min(3, kernel_lmax)
    expected = np.array([c[l * l + k] * a[l] for l in range(lmax + 1) for k in range(2 * l + 1)])
    got = convolve_zonal(c, clamped_cosine_zh(kernel_lmax))
    assert got.shape == ((lmax + 1) ** 2, 3)
    np.testing.assert_allclose(got, expected, atol=1e-14)
    np.testing.assert_allclose(convolve_zonal(c[:, 1], clamped_cosine_zh(kernel_lmax)), got[:, 1])


def test_rotate_zonal_matches_rotation_and_projection():
    zh = clamped_cosine_zh(6)
    R = random_rotation(2)
    axis = R @ [0, 0, 1]
    turned = rotate(rotate_zonal(zh, np.array([0.0, 0.0, 1.0])), R)
    np.testing.assert_allclose(rotate_zonal(zh, axis), turned, atol=1e-13)
    # max(0, axis . w) has a kink: a dense rule gets its low bands to ~1e-5
    dirs, w = gauss_legendre(300)
    proj = project(np.maximum(0.0, dirs @ axis), dirs, w, 6)
    np.testing.assert_allclose(rotate_zonal(zh, axis), proj, atol=2e-5)
    rows = rotate_zonal(zh, np.vstack([axis, -axis]))
    assert rows.shape == (2, 49)
    np.testing.assert_allclose(rows[0], eval_basis(axis[None], 6)[0] * band_factors(zh))
