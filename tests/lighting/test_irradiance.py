"""Irradiance: closed forms, the Ramamoorthi-Hanrahan accuracy, and choosing lmax."""

import numpy as np
import pytest

from shvis.lighting import synthetic as S
from shvis.lighting.bands import band_spectrum, choose_lmax
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference, irradiance_sh
from shvis.sh.sampling import sample_sphere

NORMALS = sample_sphere("fibonacci", 200)[0]


def test_constant_radiance_gives_pi():
    env = S.constant(1.0).to_environment(512)
    np.testing.assert_allclose(irradiance_from_sh(env.project(2), NORMALS), np.pi, rtol=1e-5)
    np.testing.assert_allclose(irradiance_reference(env, NORMALS), np.pi, rtol=1e-4)


def test_cosine_lobe_gives_two_pi_over_three_at_y():
    """int max(0, w.y) max(0, n.w) dw at n = +Y is int cos^2 over the hemisphere = 2 pi / 3."""
    env = S.lobe((0, 1, 0), 1).to_environment(1024)
    up = np.array([[0.0, 1.0, 0.0]])
    assert irradiance_reference(env, up)[0, 0] == pytest.approx(2 * np.pi / 3, rel=1e-4)
    # the exact coefficients of the lobe, convolved, give the same
    assert irradiance_from_sh(S.lobe((0, 1, 0), 1).coefficients(8), up)[0, 0] == pytest.approx(
        2 * np.pi / 3, rel=2e-3
    )


def test_irradiance_sh_factors():
    c = np.zeros((9, 1))
    c[4:9] = 1.0
    np.testing.assert_allclose(irradiance_sh(c)[4:9], np.pi / 4)


def test_smooth_sky_l2_within_ramamoorthi_hanrahan_bounds():
    """A gradient with a broad circumsolar glow: smooth but not band-limited."""
    env = (S.gradient(up=(0.2, 0.9, 0.1)) + S.glow(kappa=8.0)).to_environment(512)
    ref = irradiance_reference(env, NORMALS)
    approx = irradiance_from_sh(env.project(2), NORMALS)
    rel = np.abs(approx - ref) / ref.mean(axis=0)
    assert rel.mean() <= 0.01 and rel.max() <= 0.05


def test_sun_sky_needs_more_bands_and_choose_lmax_sees_it():
    smooth = choose_lmax(S.gradient().to_environment(256), purpose="irradiance", tol=0.01)
    sunny = choose_lmax(S.sun_sky().to_environment(512), purpose="irradiance", tol=0.01)
    assert smooth.lmax <= 2 and smooth.reached
    assert sunny.lmax > smooth.lmax
    assert sunny.errors[2][0] > 0.02  # several % at l = 2 with a small bright sun
    assert sunny.mean_error <= 0.01


def test_choose_lmax_radiance_purpose_and_ringing():
    choice = choose_lmax(
        S.cap((0, 1, 0), 15, 20.0).to_environment(256), purpose="radiance", tol=0.05, lmax_max=6
    )
    assert not choice.reached  # a cap's edge is not representable with 6 bands
    assert choice.ringing_minimum < 0 and choice.window == "lanczos"


def test_band_spectrum_is_the_energy_of_each_band_on_the_sphere():
    """Oracle: integral of the squared luminance of each band's part by exact quadrature."""
    from shvis.lighting.bands import LUMINANCE
    from shvis.sh import eval_basis, gauss_legendre

    lmax = 6
    light = np.random.default_rng(4).normal(size=((lmax + 1) ** 2, 3))
    spec = band_spectrum(light)
    dirs, w = gauss_legendre(2 * lmax)  # exact for products of two band-6 functions
    Y = eval_basis(dirs, lmax)
    lum = light @ LUMINANCE
    for l in range(lmax + 1):
        part = Y[:, l * l : (l + 1) ** 2] @ lum[l * l : (l + 1) ** 2]
        assert spec.per_band[l] == pytest.approx((w * part**2).sum(), rel=1e-10)
    assert spec.cumulative_fraction[-1] == pytest.approx(1.0)


def test_choose_lmax_bad_arguments():
    env = S.constant(1.0).to_environment(16)
    with pytest.raises(ValueError, match="purpose"):
        choose_lmax(env, purpose="shadow")
    with pytest.raises(ValueError, match="tol"):
        choose_lmax(env, tol=0)


def test_auto_exposure_meters_a_constant_sky_to_middle_grey():
    """L = 1 everywhere: E = pi for every normal, B = albedo, EV = log2(0.18 / albedo)."""
    from shvis.lighting.irradiance import auto_exposure

    light = S.constant(1.0).coefficients(2)
    assert auto_exposure(light, 0.8) == pytest.approx(np.log2(0.18 / 0.8), abs=1e-5)
    assert auto_exposure(4.0 * light, 0.8) == pytest.approx(np.log2(0.18 / 3.2), abs=1e-5)
    assert auto_exposure(light, (0.5, 0.5, 0.5)) == pytest.approx(np.log2(0.36), abs=1e-5)
    assert auto_exposure(np.zeros((9, 3))) == 0.0
