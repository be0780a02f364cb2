"""Environment projection against analytic coefficients, the dense product and MC error bars."""

import numpy as np
import pytest

from shvis.lighting import synthetic as S
from shvis.lighting.projection import project_latlong, project_latlong_dense
from shvis.sh import n_coeffs

BAND_LIMITED = [
    S.constant((1.0, 2.0, 0.5)),
    S.gradient(),
    S.gradient(up=(0.3, 0.2, 0.9)),
    S.lobe((0.2, 0.3, 0.9), 3, 2.0),
]


@pytest.mark.parametrize("sky", BAND_LIMITED, ids=lambda s: s.name)
def test_fejer_quadrature_reproduces_analytic_coefficients(sky):
    lmax = 6
    env = sky.to_environment(512)
    # float32 pixels: 6e-8 relative; the k=3 lobe is C2 at its horizon (1e-9 here)
    np.testing.assert_allclose(env.project(lmax, "fejer"), sky.coefficients(lmax), atol=1e-6)


@pytest.mark.parametrize("sky", BAND_LIMITED[:2], ids=lambda s: s.name)
def test_solid_angle_quadrature_converges_as_h_squared(sky):
    errs = []
    for width in (256, 512, 1024):
        env = sky.to_environment(width)
        ref = sky.coefficients(4)
        errs.append(np.abs(env.project(4) - ref).max() / np.abs(ref).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.5) & (ratios < 4.5))  # midpoint rule in theta: O(h^2)
    assert errs[-1] < 5e-6  # relative, at 1024 x 512; about 1e-6 at 2048 x 1024


def test_separable_equals_dense():
    img = np.random.default_rng(0).random((64, 128, 3))
    dense = project_latlong_dense(img, 10)
    np.testing.assert_allclose(project_latlong(img, 10, precision="float64"), dense, atol=1e-12)
    # the default float32 row product: within 1e-6 of the largest coefficient
    assert np.abs(project_latlong(img, 10) - dense).max() <= 1e-6 * np.abs(dense).max()


def test_cap_within_monte_carlo_error_bars():
    """A cap is not band-limited: the MC estimate must sit within 4 sigma of the closed form."""
    sky = S.cap((0.0, 0.6, 0.8), 30.0, 3.0)
    env = sky.to_environment(1024)
    lmax, n = 3, 40_000
    exact = sky.coefficients(lmax)
    mc = env.project(lmax, "montecarlo", n=n, seed=11)
    # per-coefficient sigma of (4 pi / N) sum L Y: sqrt(var(4 pi L Y) / N)
    d = np.random.default_rng(5).normal(size=(200_000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    from shvis.sh import eval_basis

    samples = 4 * np.pi * sky.radiance(d)[:, :1] * eval_basis(d, lmax)
    sigma = samples.std(axis=0) / np.sqrt(n)
    assert np.all(np.abs(mc[:, 0] - exact[:, 0]) < 4 * sigma + 1e-3)
    # and the quadrature at this resolution is far closer than MC
    assert np.abs(env.project(lmax)[:, 0] - exact[:, 0]).max() < 0.02


def test_cube_projection_matches_latlong():
    sky = S.gradient() + S.lobe((0.5, 0.5, 0.7), 4, 3.0)
    lat = sky.to_environment(512)
    cube = lat.to_cubemap(128)
    ref = sky.coefficients(4)
    assert np.abs(cube.project(4) - ref).max() < 2e-3 * np.abs(ref).max()


def test_projection_count_and_bad_method():
    env = S.constant(1.0).to_environment(64)
    assert env.project(3).shape == (n_coeffs(3), 3)
    with pytest.raises(ValueError, match="unknown projection method"):
        env.project(2, "magic")
    with pytest.raises(ValueError, match="wider than"):
        env.project(40)


def test_glow_coefficients_are_exact():
    sky = S.glow((0.1, 0.7, 0.7), kappa=6.0, radiance=2.0)
    env = sky.to_environment(1024)
    np.testing.assert_allclose(env.project(8, "fejer"), sky.coefficients(8), atol=2e-6)
