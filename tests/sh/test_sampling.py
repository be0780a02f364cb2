"""Sampling schemes: measures, distributions, convergence rates and exactness."""

import numpy as np
import pytest

from shvis.sh import eval_basis, gauss_legendre, n_coeffs, sample_cosine_hemisphere, sample_sphere
from shvis.sh.sampling import (
    HEMISPHERE_SCHEMES,
    SPHERE_SCHEMES,
    radical_inverse_base2,
    unit_square,
)


@pytest.mark.parametrize("scheme", SPHERE_SCHEMES)
def test_sphere_weights_and_unit_dirs(scheme):
    dirs, w = sample_sphere(scheme, 1000, seed=1)
    np.testing.assert_allclose(w.sum(), 4 * np.pi, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0, atol=1e-12)
    # int z^2 = 4 pi / 3. Uniform MC: relative stderr sqrt(4/45) / (1/3) / sqrt(1000) = 2.8 %,
    # allowed 4 sigma; the deterministic and stratified schemes are far better than 1 %.
    rtol = 4 * 0.028 if scheme == "uniform" else 0.01
    np.testing.assert_allclose((w * dirs[:, 2] ** 2).sum(), 4 * np.pi / 3, rtol=rtol)


@pytest.mark.parametrize("scheme", HEMISPHERE_SCHEMES)
def test_cosine_hemisphere(scheme):
    dirs, w = sample_cosine_hemisphere(scheme, 4096, seed=2)
    assert dirs[:, 2].min() >= 0 and len(dirs) == 4096
    # the cosine density's CDF in the polar angle: P(theta < a) = sin^2 a (Malley), and
    # azimuths uniform: compare both empirical CDFs with the closed forms (KS distance;
    # 1.63 / sqrt(N) is the 1 % critical value for i.i.d. points, the others do better)
    theta = np.sort(np.arccos(np.clip(dirs[:, 2], -1, 1)))
    ecdf = np.arange(1, len(theta) + 1) / len(theta)
    assert np.abs(ecdf - np.sin(theta) ** 2).max() < 1.63 / np.sqrt(len(theta))
    phi = np.sort(np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi))
    assert np.abs(ecdf - phi / (2 * np.pi)).max() < 1.63 / np.sqrt(len(phi))
    # the weights estimate int_H f cos: f = cos gives 2 pi / 3
    np.testing.assert_allclose((w * dirs[:, 2]).sum(), 2 * np.pi / 3, rtol=0.02)


@pytest.mark.parametrize("scheme", HEMISPHERE_SCHEMES)
def test_cosine_hemisphere_polar_angle_and_azimuth_are_independent(scheme):
    # the marginals above could come from one coordinate; the joint law of a cosine density
    # with a uniform azimuth: P(theta < 45 deg and phi < pi) = sin^2(45 deg) / 2 = 1/4
    dirs, _ = sample_cosine_hemisphere(scheme, 4096, seed=2)
    phi = np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi)
    both = np.mean((dirs[:, 2] > np.cos(np.pi / 4)) & (phi < np.pi))
    assert both == pytest.approx(0.25, abs=4 * np.sqrt(0.25 * 0.75 / 4096))


def test_a_seeded_hemisphere_is_reproducible_and_the_seed_matters():
    a, _ = sample_cosine_hemisphere("uniform", 100, seed=5)
    b, _ = sample_cosine_hemisphere("uniform", 100, seed=5)
    c, _ = sample_cosine_hemisphere("fibonacci", 100, seed=6)
    d, _ = sample_cosine_hemisphere("fibonacci", 100, seed=7)
    np.testing.assert_array_equal(a, b)
    assert np.abs(c - d).max() > 0.1


@pytest.mark.parametrize("scheme", SPHERE_SCHEMES)
def test_sphere_azimuths_cover_the_circle_once(scheme):
    # odd functions integrate to 0 over the sphere: int y = int x = 0 (a uniform estimate
    # of n = 4096 has sigma 4 pi sqrt(1/3) / 64 = 0.11; allowed 4 sigma)
    dirs, w = sample_sphere(scheme, 4096, seed=1)
    np.testing.assert_allclose(w @ dirs[:, :2], 0.0, atol=0.45)


@pytest.mark.parametrize("n", [1, 8, 9, 50, 400])
def test_gauss_legendre_takes_the_smallest_rule_with_n_points(n):
    # brute force: the product rule of band l has (l + 1) (2 l + 2) points
    lmax = next(l for l in range(100) if (l + 1) * (2 * l + 2) >= n)
    dirs, w = sample_sphere("gauss_legendre", n)
    assert len(dirs) == len(w) == (lmax + 1) * (2 * lmax + 2)
    assert len(gauss_legendre(lmax)[0]) == (lmax + 1) * (2 * lmax + 2)


def test_a_seeded_gauss_legendre_rule_is_reproducible_and_turned():
    for make in (
        lambda s: gauss_legendre(4, seed=s),
        lambda s: sample_sphere("gauss_legendre", 50, s),
    ):
        a, b, c = make(3)[0], make(3)[0], make(None)[0]
        np.testing.assert_array_equal(a, b)
        assert np.abs(a - c).max() > 0.1


def test_an_unseeded_gauss_legendre_rule_is_the_grid_of_the_definition():
    # z at scipy's Legendre roots, phi at (j + 1/2) 2 pi / (2 lmax + 2), not turned
    from scipy.special import roots_legendre

    lmax = 3
    dirs, _ = gauss_legendre(lmax)
    z = np.repeat(roots_legendre(lmax + 1)[0], 2 * lmax + 2)
    phi = np.tile(2 * np.pi * (np.arange(2 * lmax + 2) + 0.5) / (2 * lmax + 2), lmax + 1)
    np.testing.assert_allclose(dirs[:, 2], z, atol=1e-14)
    np.testing.assert_allclose(np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi), phi)


def test_seed_reproducible_and_distinct():
    a, _ = sample_sphere("uniform", 100, seed=5)
    b, _ = sample_sphere("uniform", 100, seed=5)
    c, _ = sample_sphere("uniform", 100, seed=6)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.1


@pytest.mark.parametrize("n", [1, 2, 7, 121, 128, 250, 256, 1000])
def test_stratified_returns_exactly_n_one_per_equal_area_cell(n):
    # oracle: the cell layout restated from the definition -- k = round(sqrt n) rows,
    # the first n % k rows one cell longer, each row c_r / n high: every cell 1/n
    uv = unit_square("stratified", n, seed=1)
    assert uv.shape == (n, 2)
    k = max(1, round(np.sqrt(n)))
    counts = [n // k + (r < n % k) for r in range(k)]
    edges = np.concatenate([[0.0], np.cumsum(counts) / n])
    row = np.searchsorted(edges, uv[:, 0], side="right") - 1
    col = np.floor(uv[:, 1] * np.asarray(counts)[row]).astype(int)
    cells = set(zip(row.tolist(), col.tolist(), strict=True))
    assert len(cells) == n  # no cell twice, so every cell once
    dirs, w = sample_sphere("stratified", n, seed=0)
    assert len(dirs) == n and np.isclose(w.sum(), 4 * np.pi)


@pytest.mark.parametrize("scheme", ["uniform", "stratified", "fibonacci", "hammersley"])
@pytest.mark.parametrize("seed", [None, 3])
def test_unit_square_points_are_n_pairs_in_the_half_open_square(scheme, seed):
    if scheme in ("uniform", "stratified") and seed is None:
        seed = 4
    uv = unit_square(scheme, 250, seed=seed)
    assert uv.shape == (250, 2)
    assert uv.min() >= 0.0 and uv.max() < 1.0


def test_fibonacci_points_are_the_lattice_of_the_definition():
    # ((i + 1/2) / n, frac(i / golden ratio)), golden ratio from its own definition
    n = 89
    golden = (1 + 5**0.5) / 2
    i = np.arange(n)
    np.testing.assert_allclose(unit_square("fibonacci", n)[:, 0], (i + 0.5) / n, atol=1e-15)
    np.testing.assert_allclose(unit_square("fibonacci", n)[:, 1], (i / golden) % 1.0, atol=1e-12)


def test_a_random_shift_makes_each_point_uniform_on_the_square():
    # Cranley-Patterson: one uniform shift per coordinate; over seeds, the first Fibonacci
    # point is uniform on the square, so u - v is not the same for every seed
    first = np.array([unit_square("fibonacci", 64, seed=s)[0] for s in range(400)])
    assert np.std(np.mod(first[:, 0] - first[:, 1], 1.0)) > 0.2
    assert np.abs(first.mean(axis=0) - 0.5).max() < 0.06


def test_stratified_jitter_is_uniform_and_independent_within_each_cell():
    # each point uniform in its own cell: its relative position there is uniform in [0, 1)^2
    n = 1000
    uv = unit_square("stratified", n, seed=1)
    k = round(np.sqrt(n))
    counts = np.array([n // k + (r < n % k) for r in range(k)])
    edges = np.concatenate([[0.0], np.cumsum(counts) / n])
    row = np.searchsorted(edges, uv[:, 0], side="right") - 1
    ru = (uv[:, 0] - edges[row]) / (counts[row] / n)
    rv = uv[:, 1] * counts[row] % 1.0
    sigma = np.sqrt(1 / 12 / n)
    assert abs(ru.mean() - 0.5) < 5 * sigma and abs(rv.mean() - 0.5) < 5 * sigma
    assert abs(np.mean((ru - 0.5) * (rv - 0.5))) < 5 * sigma / np.sqrt(12)


def test_radical_inverse():
    np.testing.assert_allclose(
        radical_inverse_base2(np.arange(8)), [0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875]
    )


def test_gauss_legendre_is_exact_for_band_limited_products():
    lmax = 12
    for seed in (None, 3):
        dirs, w = gauss_legendre(lmax, seed=seed)
        Y = eval_basis(dirs, lmax)
        np.testing.assert_allclose(Y.T @ (w[:, None] * Y), np.eye(n_coeffs(lmax)), atol=1e-12)


def _rms_error(scheme, n, seeds=12):
    """RMS error of the estimate of int exp(x) dw = 4 pi sinh(1)."""
    exact = 4 * np.pi * np.sinh(1.0)
    errs = []
    for seed in range(seeds):
        d, w = sample_sphere(scheme, n, seed=seed)
        errs.append((w * np.exp(d[:, 0])).sum() - exact)
    return np.sqrt(np.mean(np.square(errs)))


def test_convergence_rates_where_monte_carlo_is_slow():
    ns = np.array([64, 256, 1024, 4096])
    slope = {
        s: np.polyfit(np.log(ns), np.log([_rms_error(s, n) for n in ns]), 1)[0]
        for s in ("uniform", "stratified", "fibonacci")
    }
    assert -0.65 < slope["uniform"] < -0.35  # N^-1/2
    assert slope["stratified"] < -0.8  # jittered: N^-3/4 or better for smooth f
    assert slope["fibonacci"] < -0.8
    d, w = sample_sphere("gauss_legendre", 400)
    np.testing.assert_allclose((w * np.exp(d[:, 0])).sum(), 4 * np.pi * np.sinh(1.0), rtol=1e-13)


@pytest.mark.parametrize("n", [0, -3, 2.5])
def test_bad_counts(n):
    with pytest.raises(ValueError, match="sample count"):
        sample_sphere("uniform", n)


def test_unknown_scheme():
    with pytest.raises(
        ValueError, match="unknown sampling scheme .*choose one of uniform, stratified, fibonacci"
    ):
        sample_sphere("sobol", 10)
    with pytest.raises(
        ValueError, match="unknown hemisphere scheme .*choose one of uniform, stratified, fib"
    ):
        sample_cosine_hemisphere("gauss_legendre", 10)
