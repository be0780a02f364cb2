"""The error metrics with real error bars (the reference's noise taken out),
the ``vertex`` metric against hand numbers, and the p99 interval's coverage by simulation."""

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.error import (
    metric_error,
    quantile_interval,
    relative_error,
    vertex_relative_error,
)
from shvis.accuracy.reference import ReferenceIrradiance, reference_irradiance
from shvis.lighting.environment import Environment
from shvis.mesh import prepare_mesh

SKY = np.array([1.0, 2.0, 3.0])


def test_without_noise_the_error_is_the_deviation_per_channel():
    """Hand numbers: an exact reference (stderr 0) of 2 everywhere; the error is ``|d|`` per
    channel averaged over RGB, over the mean reference irradiance."""
    ref = ReferenceIrradiance(np.arange(2), np.full((2, 3), 2.0), np.zeros((2, 3)), rays=64)
    estimate = ref.irradiance + np.array([[0.5, 0.2, 0.0], [-0.5, -0.3, 0.3]])
    np.testing.assert_allclose(relative_error(estimate, ref), [0.7 / 3 / 2.0, 1.1 / 3 / 2.0])


def test_a_model_within_tol_only_once_the_reference_noise_is_taken_out():
    """A convex sphere under a constant sky: the exact irradiance is ``pi L`` at every
    vertex (nothing occludes). A model 2 % above it, against a 256-ray reference whose
    error bars are about 3 %: with the noise left in, the error reads about 2.9 % and
    misses a 2 % tol; with the reported standard error taken out it meets it."""
    env = Environment.from_array(np.broadcast_to(SKY, (32, 64, 3)).copy(), "latlong")
    sphere = prepare_mesh(pv.Sphere(theta_resolution=24, phi_resolution=24))
    ref = reference_irradiance(sphere, env, rays=256, seed=2)
    exact = np.pi * SKY
    assert ref.stderr.min() > 0  # real error bars, not zero
    assert np.mean(ref.stderr / exact) == pytest.approx(0.03, rel=0.3)
    model = np.broadcast_to(1.02 * exact, ref.irradiance.shape)
    noisy = ReferenceIrradiance(ref.vertices, ref.irradiance, np.zeros_like(ref.stderr), 256)
    tol = 0.02
    with_noise = relative_error(model, noisy).mean()
    without = relative_error(model, ref).mean()
    assert with_noise > 1.2 * tol  # the noise alone would fail the model
    assert without < 0.9 * tol  # the noise taken out, it passes
    # and the exact irradiance itself reads as the noise alone: far less once it is out
    perfect = np.broadcast_to(exact, ref.irradiance.shape)
    assert relative_error(perfect, ref).mean() < 0.5 * relative_error(perfect, noisy).mean()


def test_the_vertex_metric_divides_by_the_vertex_own_irradiance_floored():
    """Hand numbers: references 10, 1 and 0 (mean 11/3); each estimate 0.5 too high, no
    noise. mean metric: 0.5 / (11/3) everywhere; vertex metric: 0.5/10, 0.5/1 and, the
    black vertex floored at 5 % of the mean, 0.5 / (0.05 * 11/3)."""
    irradiance = np.repeat([[10.0], [1.0], [0.0]], 3, axis=1)
    ref = ReferenceIrradiance(np.arange(3), irradiance, np.zeros((3, 3)), rays=64)
    estimate = irradiance + 0.5
    mean = 11.0 / 3.0
    np.testing.assert_allclose(relative_error(estimate, ref), [0.5 / mean] * 3)
    np.testing.assert_allclose(
        vertex_relative_error(estimate, ref), [0.05, 0.5, 0.5 / (0.05 * mean)]
    )
    np.testing.assert_allclose(
        metric_error("vertex", estimate, ref), [0.05, 0.5, 0.5 / (0.05 * mean)]
    )
    np.testing.assert_allclose(metric_error("mean", estimate, ref), [0.5 / mean] * 3)
    with pytest.raises(ValueError):
        metric_error("median", estimate, ref)


def test_a_shadow_reads_large_by_the_vertex_metric_and_small_by_the_mean():
    """A model that is 30 % off in the 10 % of vertices that are in shadow (irradiance 0.1 of
    the lit ones) and exact elsewhere: mean metric about 0.3 %, vertex metric 3 %."""
    irradiance = np.ones((1000, 3))
    irradiance[:100] = 0.1
    ref = ReferenceIrradiance(np.arange(1000), irradiance, np.zeros((1000, 3)), rays=64)
    estimate = irradiance.copy()
    estimate[:100] *= 1.3
    mean = relative_error(estimate, ref).mean()
    vertex = vertex_relative_error(estimate, ref).mean()
    assert mean == pytest.approx(0.03 * 0.1 / irradiance.mean(axis=1).mean())
    assert vertex == pytest.approx(0.03)


@pytest.mark.parametrize("n", [200, 1024, 4000])
def test_the_p99_interval_covers_the_true_p99_at_its_level(n):
    """Exponential errors (p99 = ln 100 exactly): over 400 seeded samples of ``n`` the 95 %
    interval holds the true p99 at least 93 % of the times it is bounded; at 200 samples it
    cannot be bounded from above (the top rank needed lies past the sample)."""
    truth = np.log(100.0)
    rng = np.random.default_rng(4)
    hits, bounded = 0, 0
    for _ in range(400):
        lo, hi = quantile_interval(rng.exponential(size=n))
        bounded += np.isfinite(hi)
        hits += lo <= truth <= hi
    if n == 200:
        assert bounded == 0
        return
    assert bounded == 400
    assert 0.93 <= hits / 400 <= 0.995  # at its level: neither short nor vacuously wide
