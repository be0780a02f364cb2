"""Undo and redo of display, angle, placement and lamp changes; a drag is one step."""

import numpy as np
from PyQt5.QtGui import QKeySequence

from shvis.app.model import MeshEntry, SceneModel
from shvis.app.undo import UndoStack
from shvis.bake.keyframes import bake_keyframes, hinged_box
from shvis.lighting.local import SphereLight
from shvis.shading.display import DisplayState


def test_three_changes_undo_to_the_start_and_redo_to_the_end():
    model = SceneModel(display=DisplayState(lmax=4))
    stack = UndoStack(model)
    model.set_lmax(2)
    model.set_display(exposure=1.5)
    model.set_env_angles(40.0, 0.0, 0.0)
    assert [stack.undo() for _ in range(3)] == [True, True, True]
    assert (model.lmax, model.display.exposure, model.env_angles) == (4, 0.0, (0.0, 0.0, 0.0))
    assert model.display == DisplayState(lmax=4) and model.auto_exposure is True
    assert not stack.undo()  # nothing before the start
    assert [stack.redo() for _ in range(3)] == [True, True, True]
    assert (model.lmax, model.display.exposure, model.env_angles) == (2, 1.5, (40.0, 0.0, 0.0))
    assert not stack.redo()
    stack.undo()
    assert model.env_angles == (0.0, 0.0, 0.0) and stack.can_redo
    model.set_display(sh_scale=2.0)  # a new change after an undo: nothing to redo
    assert not stack.can_redo and not stack.redo()
    assert model.env_angles == (0.0, 0.0, 0.0) and model.display.sh_scale == 2.0


def test_a_drag_is_one_step_and_showing_the_model_again_is_none(small_baked):
    model = SceneModel(display=DisplayState(lmax=4))
    model.add_mesh(MeshEntry("blob", small_baked))
    stack = UndoStack(model)
    model.set_env_angles(0.0, 0.0, 0.0)  # the same angles again (a control showing them)
    model.set_display(lmax=4)
    assert not stack.can_undo
    stack.begin_group()
    for yaw in (10.0, 20.0, 30.0):
        model.set_env_angles(yaw, 5.0, 0.0)
    stack.end_group()
    model.set_env_angles(45.0, 5.0, 0.0)
    stack.undo()
    assert model.env_angles == (30.0, 5.0, 0.0)
    stack.undo()
    assert model.env_angles == (0.0, 0.0, 0.0) and not stack.can_undo
    lamp = SphereLight([1.0, 2.0, 0.0], 0.1, [10.0, 10.0, 10.0])
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    model.set_lamps([lamp], strength=2.0)
    model.set_mesh_placement(0, turn, [1.0, 0.0, -2.0])
    stack.undo()
    np.testing.assert_array_equal(model.meshes[0].rotation, np.eye(3))
    np.testing.assert_array_equal(model.meshes[0].translation, [0.0, 0.0, 0.0])
    assert model.lamps == (lamp,)
    stack.undo()
    assert model.lamps == () and model.lamp_strength == 1.0
    stack.redo()
    stack.redo()
    assert model.lamps == (lamp,) and model.lamp_strength == 2.0
    np.testing.assert_array_equal(model.meshes[0].rotation, turn)
    np.testing.assert_array_equal(model.meshes[0].translation, [1.0, 0.0, -2.0])


def test_the_edit_menu_undoes_a_toolbar_change(window):
    window.undo_stack.clear()
    assert window.undo_action.shortcut() == QKeySequence("Ctrl+Z")
    assert window.redo_action.shortcut() == QKeySequence("Ctrl+Shift+Z")
    window.display_controls.lmax_box.setValue(2)
    assert window.model.lmax == 2
    window.undo_action.trigger()
    assert window.model.lmax == 4 and window.display_controls.lmax_box.value() == 4
    window.redo_action.trigger()
    assert window.model.lmax == 2 and window.display_controls.lmax_box.value() == 2


def test_a_pose_change_undoes_to_the_bake_of_the_old_pose():

    box, hinge = hinged_box(resolution=4)
    keyframes = bake_keyframes(box, 1, hinge, (0.0, 60.0), lmax=2, mode="unshadowed")
    model = SceneModel(display=DisplayState(lmax=2))
    model.add_mesh(MeshEntry("box", None, keyframes=keyframes, pose=0.0))
    stack = UndoStack(model)
    model.set_pose(0, 60.0)
    stack.undo()
    entry = model.meshes[0]
    assert entry.pose == 0.0
    np.testing.assert_array_equal(entry.baked.points, keyframes.at(0.0).points)
    stack.redo()
    np.testing.assert_array_equal(entry.baked.points, keyframes.at(60.0).points)
    assert not np.array_equal(keyframes.at(0.0).points, keyframes.at(60.0).points)
