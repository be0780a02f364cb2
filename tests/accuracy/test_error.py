"""``relative_error`` with real error bars: the reference's noise taken out in quadrature."""

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.error import relative_error
from shvis.accuracy.reference import ReferenceIrradiance, reference_irradiance
from shvis.lighting.environment import Environment
from shvis.mesh import prepare_mesh

SKY = np.array([1.0, 2.0, 3.0])


def test_the_noise_comes_out_in_quadrature_per_channel():
    """Hand numbers: reference 2 everywhere with standard error 0.3; per channel
    ``sqrt(max(0, d^2 - 0.09))`` -- 0.4 for d = 0.5, 0 for d = 0.2 (inside the noise)."""
    ref = ReferenceIrradiance(np.arange(2), np.full((2, 3), 2.0), np.full((2, 3), 0.3), rays=64)
    estimate = ref.irradiance + np.array([[0.5, 0.2, 0.0], [-0.5, -0.3, 0.3]])
    np.testing.assert_allclose(relative_error(estimate, ref), [0.4 / 3 / 2.0, 0.4 / 3 / 2.0])
    exact = ReferenceIrradiance(ref.vertices, ref.irradiance, np.zeros((2, 3)), rays=64)
    np.testing.assert_allclose(relative_error(estimate, exact), [0.7 / 3 / 2.0, 1.1 / 3 / 2.0])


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
