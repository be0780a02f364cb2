"""A hybrid mesh that turns at once: once refined, the picture is the fully traced one."""

import time

import numpy as np
import pytest

from shvis.bake import bake
from shvis.lighting.lights import extract_lights
from shvis.render.mesh_controller import SHMeshController
from shvis.render.scene import set_view
from shvis.sh import rotate
from shvis.sh.euler import axis_rotation, euler_yaw_pitch_roll
from tests.render.conftest import gpu_matches_cpu, image_diff, shot
from tests.render.test_hybrid_render import sun_and_sky

#: Seconds a refinement may take before the test calls it stuck (a guard, not a timing).
STUCK = 30.0


@pytest.fixture(scope="module")
def scene(blob_mesh):
    split = extract_lights(sun_and_sky(), max_lights=1)
    return bake(blob_mesh, 2, "shadowed", 64), split


def turn_object(ctrl, split):
    ctrl.set_rotation(axis_rotation("y", 0.4) @ axis_rotation("x", 0.2))


def turn_environment(ctrl, split):
    """What the workbench's yaw and pitch do: the SH and the lights turned alike."""
    R = euler_yaw_pitch_roll(35.0, -20.0, 0.0)
    light = rotate(split.residual_sh(2), R)
    ctrl.update(light=light, lights=tuple(lit.rotated(R) for lit in split.lights))


@pytest.mark.parametrize("turn", [turn_object, turn_environment])
def test_after_the_refinement_the_picture_is_the_fully_traced_one(plotter, scene, turn):
    baked, split = scene
    ctrl = SHMeshController(
        plotter, baked, split.residual_sh(2), lights=split.lights, progressive=True
    )
    ctrl.set_display(exposure=-6.0)
    set_view(plotter, baked, "iso")
    turn(ctrl, split)
    assert ctrl.refining
    gpu_matches_cpu(plotter, ctrl)  # the estimate is what both pictures show
    start = time.monotonic()
    while ctrl.refining:
        assert time.monotonic() - start < STUCK, "the refinement never converged"
        ctrl.refine()
        time.sleep(0.002)
    traced = SHMeshController(
        plotter, baked, ctrl.world_light, lights=ctrl.lights, state=ctrl.state
    )  # a fresh controller: every vertex traced at once
    traced.set_rotation(ctrl.rotation, render=False)
    traced.set_visible(False)
    refined = ctrl.cpu_colors().astype(int)
    assert np.abs(refined - traced.cpu_colors().astype(int)).max() <= 1
    # on the GPU as refine() left it, against the fully traced mesh's picture
    shown = shot(plotter)
    ctrl.set_visible(False)
    traced.set_visible(True)
    assert image_diff(shown, shot(plotter))[1] <= 1 and shown.mean() > 10
