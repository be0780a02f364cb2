"""A near lamp on the GPU (distance-weighted SH in the vertex shader) against numpy."""

import numpy as np
import pytest

from shvis.lighting import synthetic as S
from shvis.lighting.local import SphereLight, distance_weights
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh import rotate
from shvis.sh.euler import axis_rotation
from tests.render.conftest import gpu_matches_cpu, image_diff, shot


@pytest.mark.parametrize("path", ["attributes", "texture"])
@pytest.mark.parametrize("strength", [0.0, 1.0])
def test_the_lamp_on_the_gpu_equals_the_cpu_reference(plotter, baked_blobs, path, strength):
    baked = baked_blobs[4]
    sky = S.gradient().to_environment(64).project(4) * 0.2
    lamp = SphereLight([1.6, 1.2, 0.4], 0.3, [60.0, 50.0, 40.0])
    ctrl = add_sh_mesh(plotter, baked, sky, path=path, exposure=-3.0)
    set_view(plotter, baked, "iso")
    dark = shot(plotter)
    ctrl.set_lamps([lamp], strength=strength)
    for turn in (np.eye(3), axis_rotation("y", 1.2)):  # the lamp stays put, the blob turns
        ctrl.set_rotation(turn)
        gpu_matches_cpu(plotter, ctrl)
    ctrl.set_rotation(np.eye(3))
    assert shot(plotter).mean() > dark.mean() + 3  # the lamp lights the blob
    ctrl.set_lamps(())
    assert image_diff(shot(plotter), dark)[1] <= 1  # and without it, the picture before


def test_the_cpu_lamp_term_is_the_weighted_dot_product(plotter, baked_blobs):
    baked = baked_blobs[2]
    lamp = SphereLight([0.0, 2.0, 0.0], 0.25, [1.0, 1.0, 1.0])
    ctrl = add_sh_mesh(plotter, baked, np.zeros((9, 3)), lamps=[lamp])
    (local,) = ctrl.local_lightings()
    points = np.asarray(baked.points)
    np.testing.assert_allclose(local.weights, distance_weights(lamp, points, local.origin))
    transfer = np.asarray(baked["sh_transfer"], np.float64)
    expected = np.pi * (transfer @ local.sh) * local.weights[:, None]
    np.testing.assert_allclose(ctrl.model_irradiance(), expected, rtol=1e-6, atol=1e-9)
    with pytest.raises(ValueError, match="SphereLight"):
        ctrl.set_lamps(["lamp"])


@pytest.mark.parametrize("path", ["attributes", "texture"])
def test_two_lamps_add_up_and_the_gpu_follows(plotter, baked_blobs, path):
    """Light is linear: two lamps light the blob as the sum of each alone (CPU), and the
    shader's loop over lamps draws what the CPU computes."""
    baked = baked_blobs[4]
    sky = S.gradient().to_environment(64).project(4) * 0.2
    warm = SphereLight([1.6, 1.2, 0.4], 0.3, [60.0, 50.0, 40.0])
    cold = SphereLight([-1.4, 0.4, 1.2], 0.2, [10.0, 30.0, 80.0])
    ctrl = add_sh_mesh(plotter, baked, sky, path=path, exposure=-3.0)
    set_view(plotter, baked, "iso")
    base = ctrl.model_irradiance()
    alone = []
    for lamp in (warm, cold):
        ctrl.set_lamps([lamp], strength=1.0, render=False)
        alone.append(ctrl.model_irradiance() - base)
    ctrl.set_lamps([warm, cold], render=False)
    np.testing.assert_allclose(ctrl.model_irradiance() - base, alone[0] + alone[1], rtol=1e-9)
    gpu_matches_cpu(plotter, ctrl)
    ctrl.set_rotation(axis_rotation("y", 0.7))
    gpu_matches_cpu(plotter, ctrl)


def test_a_window_lamp_on_the_gpu_equals_the_cpu_and_turns_with_its_mesh(plotter, baked_blobs):
    from shvis.lighting.local import RectLight

    baked = baked_blobs[4]
    sky = S.gradient().to_environment(64).project(4) * 0.2
    window = RectLight([0.3, 2.0, 0.2], [0.6, 0.0, 0.0], [0.0, 0.0, 0.4], [40.0, 40.0, 30.0])
    ctrl = add_sh_mesh(plotter, baked, sky, exposure=-3.0, lamps=[window])
    set_view(plotter, baked, "iso")
    gpu_matches_cpu(plotter, ctrl)
    (seen,) = ctrl.local_lightings()  # the window seen from the blob's centre, object frame
    np.testing.assert_allclose(seen.sh, window.sh_at(seen.origin[None], 4)[0])
    turn = axis_rotation("x", np.pi)  # upside down: the window now lies below the blob
    ctrl.set_rotation(turn)
    (turned,) = ctrl.local_lightings()
    np.testing.assert_allclose(turned.position, turn.T @ window.position, atol=1e-12)
    # what the turned blob sees is the world's view of the window turned by R^T (SH rotation)
    world = window.sh_at((turn @ turned.origin)[None], 4)[0]
    np.testing.assert_allclose(turned.sh, rotate(world, turn.T), atol=1e-9)
    gpu_matches_cpu(plotter, ctrl)
