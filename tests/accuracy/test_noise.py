"""The error view's error of a model better than its reference's noise, against a truth.

The truth is an independent high-ray reference (16384 rays, another seed) on a third of
the vertices of a small generated blob under a sky with a soft bright glow; the model, pure
SH at lmax 2 from a 64-ray shadowed bake, is about 1.5 % off -- a quarter of the 128-ray
reference's noise (about 6 %). Per-vertex quadrature (``sqrt(max(0, d^2 - s^2))``) reads
about 1.5x the truth there; the deconvolution and the refined reference stay within 1.3x.
"""

import numpy as np
import pytest

from shvis.accuracy.error import below_reference_noise, relative_error
from shvis.accuracy.noise import NOISE_SIGMAS, noise_free_magnitude
from shvis.accuracy.reference import reference_irradiance
from shvis.accuracy.refine import refine_reference
from shvis.bake import bake
from shvis.bake.traced import BakeCancelled
from shvis.lighting import synthetic
from shvis.mesh import generate
from shvis.shading.display import DisplayState
from shvis.shading.shade import model_irradiance

TRUTH_RAYS = 16384
RAYS = 128


@pytest.fixture(scope="module")
def below_noise_scene():
    mesh = generate.blob(400, seed=1)
    sky = synthetic.gradient(
        (0.35, 0.55, 1.1), (0.9, 0.95, 1.05), (0.22, 0.2, 0.18)
    ) + synthetic.glow((0.45, 0.6, 0.66), 60.0, (18.0, 16.5, 15.0))
    env = sky.to_environment(128)
    baked = bake(mesh, 2, "shadowed", 64)
    model = model_irradiance(baked, env.project(2), DisplayState(lmax=2))
    ref = reference_irradiance(baked, env, rays=RAYS, seed=1)
    sub = np.arange(0, baked.n_points, 3)
    truth = reference_irradiance(baked, env, rays=TRUTH_RAYS, seed=7, vertices=sub)
    scale = truth.irradiance.mean()
    true_error = np.abs(model[sub] - truth.irradiance).mean(axis=1) / scale
    truth_noise = truth.stderr.mean() / scale
    return baked, env, model, ref, sub, true_error, truth_noise


def test_the_mean_error_below_the_noise_is_within_1_3x_of_a_high_ray_truth(below_noise_scene):
    baked, _, model, ref, sub, true_error, truth_noise = below_noise_scene
    true = true_error.mean()
    noise = ref.stderr.mean() / ref.irradiance.mean()
    assert noise > 3 * true  # the model is far better than its reference's noise
    assert truth_noise < 0.4 * true  # the truth resolves the error (|d| overstates by <8 %)
    shown = relative_error(model, ref)[sub].mean()
    assert true / 1.3 <= shown <= 1.3 * true, (shown, true)
    # most vertices are below the reference's noise there: the view marks them
    below = below_reference_noise(model, ref)
    d, s = (model - ref.irradiance).mean(axis=1), ref.stderr.mean(axis=1)
    np.testing.assert_array_equal(below, np.abs(d) <= 2 * s)
    assert below.mean() > 0.8


def test_refining_where_the_noise_hides_the_error_meets_the_truth_and_its_fraction(
    below_noise_scene,
):
    baked, env, model, ref, sub, true_error, _ = below_noise_scene
    calls = []
    refined = refine_reference(
        baked, env, ref, model, 16 * RAYS, seed=3, progress=lambda d, t: calls.append((d, t))
    )
    counts = refined.ray_counts()
    assert counts.min() >= RAYS and counts.max() == 16 * RAYS
    assert refined.describe() == f"{counts.min()}-{16 * RAYS}-ray"
    # where the cap was not reached the noise ends below half the model's error there
    error = noise_free_magnitude(model - refined.irradiance, refined.stderr).mean(axis=1)
    uncapped = counts < 16 * RAYS
    assert np.all(refined.stderr.mean(axis=1)[uncapped] < 0.5 * error[uncapped])
    # pooled rays: the noise falls as 1/sqrt(rays) against the first trace
    ratio = refined.stderr.mean(axis=1) / ref.stderr.mean(axis=1)
    assert np.median(ratio[counts == 16 * RAYS]) == pytest.approx(0.25, rel=0.25)
    shown = relative_error(model, refined)[sub].mean()
    assert true_error.mean() / 1.3 <= shown <= 1.3 * true_error.mean()
    done = [d for d, _ in calls]
    assert done == sorted(done) and calls[-1][0] == calls[-1][1]
    with pytest.raises(BakeCancelled):
        refine_reference(baked, env, ref, model, 16 * RAYS, cancel=lambda: True)


def test_the_deconvolution_finds_the_mean_error_under_three_times_more_noise():
    """Simulated: errors ``|e|`` exponential (mean 1) with random signs, Gaussian noise of
    standard deviation 3 per element (its own scale drawn per element, known). The
    posterior means average to the mean ``|e|`` within 15 %; the quadrature reads >1.25x.
    With no noise the magnitude is ``|d|`` itself."""
    rng = np.random.default_rng(5)
    n = 20000
    e = rng.exponential(size=n) * rng.choice([-1.0, 1.0], size=n)
    s = 3.0 * rng.uniform(0.5, 1.5, size=n)
    d = e + rng.normal(size=n) * s
    assert noise_free_magnitude(d, s).mean() == pytest.approx(1.0, rel=0.15)
    assert np.sqrt(np.maximum(d**2 - s**2, 0)).mean() > 1.25
    np.testing.assert_array_equal(noise_free_magnitude(d, np.zeros(n)), np.abs(d))
    assert NOISE_SIGMAS == 2.0
