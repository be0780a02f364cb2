"""Meshes lighting each other in the workbench, and dragging things in the view (Qt, VTK)."""

import numpy as np
import pytest
import pyvista as pv

from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.lighting.environment import Environment
from shvis.mesh import prepare_mesh
from tests.app.test_workbench import display_point, middle_drag, view_pixels


def facing(ctrl, direction):
    normals = np.asarray(ctrl.baked.point_data["Normals"])
    return ctrl.model_irradiance()[np.argmax(normals @ np.asarray(direction, float)), 0]


@pytest.fixture
def two_meshes(window):
    """The blob and a big grey ball beside it, on +x, under a uniform sky: the ball is
    darker than the sky it hides (albedo 0.3), so it darkens whatever faces it."""
    window.model.set_environment(Environment.from_array(np.ones((32, 64, 3)), "latlong"))
    window.model.set_display(albedo=(0.3, 0.3, 0.3))
    ball = bake(prepare_mesh(pv.Sphere(radius=0.6)), 4, "unshadowed")
    window.model.add_mesh(MeshEntry("ball", ball, translation=(1.8, 0.0, 0.0)))
    window.plotter.reset_camera()
    return window


def test_the_view_menu_lets_the_meshes_light_each_other_and_back(two_meshes):
    win = two_meshes
    blob = win.view.meshes[0]
    np.testing.assert_allclose(win.view.meshes[1].translation, [1.8, 0, 0])
    before, alone = view_pixels(win), facing(blob, [1, 0, 0])
    away = facing(blob, [-1, 0, 0])
    win.neighbours_action.trigger()  # the menu item, as a click does
    assert win.model.neighbours and win.view.neighbourhood is not None
    assert facing(blob, [1, 0, 0]) < 0.97 * alone  # the ball hides sky from that side
    assert facing(blob, [-1, 0, 0]) == pytest.approx(away, rel=0.01)
    assert np.abs(view_pixels(win) - before).max() > 3
    win.model.set_visible(1, False)  # a hidden mesh lights nothing
    assert facing(blob, [1, 0, 0]) == pytest.approx(alone, rel=1e-6)
    win.model.set_visible(1, True)
    win.neighbours_action.trigger()
    assert not win.model.neighbours and win.view.neighbourhood is None
    assert facing(blob, [1, 0, 0]) == pytest.approx(alone, rel=1e-6)
    assert np.abs(view_pixels(win) - before).max() <= 1


def test_a_middle_drag_of_the_ball_towards_the_blob_changes_it_more(two_meshes):
    win = two_meshes
    blob, ball = win.view.meshes
    origin = np.asarray(blob.baked.center)

    def change_facing_the_ball():
        """How much the ball darkens the blob's vertex facing it (irradiance, channel 0)."""
        towards = ball.translation - origin
        win.model.set_neighbours(False)
        alone = facing(blob, towards / np.linalg.norm(towards))
        win.model.set_neighbours(True)
        return alone - facing(blob, towards / np.linalg.norm(towards))

    before = change_facing_the_ball()
    assert before > 0
    win.model.set_selected(1)
    win.plotter.render()
    at = display_point(win, (1.8, 0.0, 0.0))
    towards = display_point(win, origin)
    third = (at[0] + (towards[0] - at[0]) // 3, at[1] + (towards[1] - at[1]) // 3)
    middle_drag(win, at, third)  # a third of the way in
    moved = win.model.meshes[1].translation
    assert np.linalg.norm(moved - origin) < 1.6  # the model knows where it went
    np.testing.assert_allclose(ball.translation, moved)
    assert change_facing_the_ball() > 1.2 * before  # closer: a bigger change


def test_dragging_the_lamps_sphere_moves_the_lamp(window):
    win = window
    panel = win.lamp_panel
    panel.boxes["radiance"].setValue(400.0)
    panel.on.setChecked(True)
    start = win.model.lamps[0].position.copy()
    win.plotter.reset_camera()
    win.plotter.render()
    at = display_point(win, start)
    middle_drag(win, at, (at[0] - 60, at[1]))
    moved = win.model.lamps[0].position
    assert np.linalg.norm(moved - start) > 0.1
    assert win.view.meshes[0].lamps[0].position[0] == pytest.approx(moved[0])  # lit there
    assert panel.boxes["x"].value() == pytest.approx(moved[0], abs=0.01)  # the dock follows
    np.testing.assert_allclose(
        np.asarray(win.view.lamp_actors[0].GetCenter()), moved, atol=0.02
    )  # redrawn where it was let go


def test_the_materials_row_makes_one_part_glass(window):
    from shvis.lighting.reflection import Material
    from shvis.mesh import generate as G

    win = window
    scene = bake(G.demo_scene(3000), 2, "unshadowed")
    win.model.add_mesh(MeshEntry("scene", scene))  # selected: blob part 0, ground part 1
    win.model.set_visible(0, False)
    win.plotter.reset_camera()
    lst = win.mesh_list
    assert [lst.part.itemText(i) for i in range(lst.part.count())] == [
        "all parts", "part 0", "part 1",
    ]  # fmt: skip
    before = view_pixels(win)
    lst.part.setCurrentIndex(2)
    lst.part.activated.emit(2)
    lst.mirror.setValue(0.04)
    lst.glass.setValue(0.8)
    assert win.model.meshes[1].materials == {1: Material(0.04, transmission=0.8)}
    ctrl = win.view.meshes[1]
    assert ctrl.has_glass and ctrl.actor.GetForceTranslucent()
    # the ground lets the dark background through: darker where it was -- and the blob,
    # opaque, is still drawn (Qt's multisampled window drew nothing with depth peeling)
    glass = view_pixels(win)
    assert glass.mean() < before.mean() - 2
    blob_points = np.asarray(scene.points)[np.asarray(scene.point_data["part_id"]) == 0]
    blob = display_point(win, blob_points.mean(axis=0))
    row, col = glass.shape[0] - 1 - blob[1], blob[0]
    assert np.abs(glass[row, col] - before[row, col]).max() <= 6
    lst.part.setCurrentIndex(1)
    lst.part.activated.emit(1)
    assert lst.mirror.value() < 0 and lst.glass.value() == 0  # part 0 is still diffuse
    lst.part.setCurrentIndex(0)
    lst.part.activated.emit(0)
    lst.mirror.setValue(-0.01)  # all parts diffuse again
    assert win.model.meshes[1].materials == {}
    after = view_pixels(win)
    assert not win.view.meshes[0].actor.GetVisibility()  # hidden through every change
    assert np.abs(after - before).max() <= 2
