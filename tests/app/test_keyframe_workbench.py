"""The pose slider of a keyframed mesh in the workbench (real Qt, VTK)."""

import numpy as np
import pytest

from shvis.app.model import MeshEntry
from shvis.bake.keyframes import bake_keyframes, hinged_box
from tests.app.test_workbench import view_pixels


@pytest.fixture(scope="module")
def lid():
    mesh, hinge = hinged_box(resolution=8)
    return bake_keyframes(mesh, 1, hinge, [0, 60, 120], lmax=4, rays=32)


def test_the_pose_slider_swings_the_lid_and_the_shader_blends_the_keyframes(window, lid):
    window.model.add_mesh(MeshEntry("lid", None, keyframes=lid, pose=30.0))
    index = len(window.model.meshes) - 1
    slider = window.mesh_list.pose
    assert slider.isEnabled() and (slider.minimum(), slider.maximum()) == (0, 120)
    assert slider.value() == 30
    before = view_pixels(window)
    slider.setValue(90)
    ctrl = window.view.meshes[index]
    assert ctrl.pose == 90.0 and window.model.meshes[index].pose == 90.0
    np.testing.assert_allclose(
        np.asarray(window.model.meshes[index].baked["ao"]), np.asarray(lid.at(90.0)["ao"])
    )
    after = view_pixels(window)
    assert np.abs(after - before).mean() > 0.1  # the lid moved (0 when nothing does)
    window.model.set_selected(0)  # the blob has no keyframes: the slider is off
    assert not slider.isEnabled()
    with pytest.raises(ValueError, match="no keyframes"):
        window.model.set_pose(0, 10.0)
