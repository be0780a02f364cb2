"""The workbench under Xvfb: panels, controls -> uniforms and pixels, errors, baking."""

import numpy as np
import pytest
from vtkmodules.vtkCommonCore import reference

from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.bake.settings import BakeSettings
from shvis.mesh import generate as G
from shvis.render.variant import KIND_IDS
from tests.app.conftest import grab_array

PANELS = [
    "Basis lobes",
    "Accuracy",
    "Band spectrum",
    "Speed vs accuracy",
    "Rotation sparsity",
    "AO field",
    "Sample distribution",
]


def uniform(ctrl, name):
    value = reference(0.0)
    assert ctrl.vertex_uniforms.GetUniformf(name, value)
    return float(value)


def view_pixels(window):
    window.plotter.render()
    return np.asarray(window.plotter.screenshot(), int)


def test_window_opens_with_every_panel(window, qtbot):
    assert sorted(window.panels) == sorted(PANELS)
    window.flush_panels()
    for title in ("Rotation sparsity", "AO field", "Sample distribution", "Basis lobes"):
        pixels = grab_array(window.panels[title])
        assert pixels.std() > 10, title  # a drawn picture, not a blank widget
    assert view_pixels(window).std() > 5


def test_controls_update_uniforms_and_pixels(window, qtbot):
    ctrl = window.view.meshes[0]
    before = view_pixels(window)
    window.display_controls.exposure_box.setValue(-1.0)
    ctrl = window.view.meshes[0]
    assert uniform(ctrl, "shvisExposure") == pytest.approx(-1.0)
    brighter = view_pixels(window)
    assert brighter.mean() > before.mean() + 3
    window.display_controls.lmax_box.setValue(2)
    assert window.model.lmax == 2 and window.view.meshes[0].lmax == 2
    window.display_controls.mode_box.setCurrentText("ao")
    window.display_controls.mode_box.activated.emit(0)
    window.flush_panels()
    assert window.model.display.mode == "ao"
    assert window.view.meshes[0].variant.kind == KIND_IDS["ao"]  # the AO grey
    assert window.panels["AO field"].ao_only.isChecked()
    window.model.set_selected(None)  # no yellow bounding box over the mesh
    ao = view_pixels(window)
    h, w, _ = ao.shape
    centre = ao[h // 2 - 10 : h // 2 + 10, w // 2 - 10 : w // 2 + 10]  # the mesh, not the sky
    assert np.abs(centre[..., 0] - centre[..., 2]).max() <= 1  # AO is grey


def test_environment_rotation_updates_light_and_sparsity_panel(window, qtbot):
    ctrl = window.view.meshes[0]
    window.flush_panels()
    label = window.panels["Rotation sparsity"].label.text()
    assert label.startswith("non-zero 25 of")  # identity: only the diagonal
    before = view_pixels(window)
    window.light_controls.yaw.setValue(120)
    assert window.model.env_angles[0] == 120
    window.flush_panels()
    assert not window.panels["Rotation sparsity"].label.text().startswith("non-zero 25 of")
    after = view_pixels(window)
    assert np.abs(after - before).mean() > 1
    assert ctrl is window.view.meshes[0]  # same actor: uniforms changed, nothing rebuilt


def test_choosing_a_lobe_shows_that_coefficient(window, qtbot):
    lobes = window.panels["Basis lobes"]
    lobes.choice.setCurrentIndex(3)  # Y[1,0] is index 2
    assert window.model.display.mode == "coeff:2"
    lobes.choice.setCurrentIndex(0)
    assert window.model.display.mode == "sh_ao"


def test_bad_files_show_a_dialog_and_keep_the_scene(window, errors, tmp_path, qtbot):
    (tmp_path / "bad.ply").write_text("not a ply")
    env_before, meshes_before = window.model.environment, list(window.model.meshes)
    with qtbot.waitSignal(window.jobs.finished, timeout=60_000):
        window.open_mesh(str(tmp_path / "bad.ply"))  # read off the GUI thread
    (tmp_path / "bad.exr").write_text("not an exr")
    assert not window.open_environment(str(tmp_path / "bad.exr"))
    assert [t for t, _ in errors] == ["Cannot open mesh", "Cannot open environment"]
    assert "bad.ply" in errors[0][1] and "bad.exr" in errors[1][1]
    assert window.model.environment is env_before and window.model.meshes == meshes_before


def test_bake_cancel_changes_nothing_and_bake_to_the_end_updates_the_ao_panel(
    window, qtbot, tmp_path
):
    big = G.blob(150_000, seed=3)
    meshes_before = list(window.model.meshes)
    job = window.jobs.start_bake(big, "big", BakeSettings(lmax=4, mode="shadowed", rays=512))
    qtbot.waitUntil(lambda: job.isRunning(), timeout=5000)
    job.cancel()
    with qtbot.waitSignal(window.jobs.finished, timeout=60_000):
        pass
    job.wait()
    assert window.model.meshes == meshes_before
    assert not list((tmp_path / "cache").rglob("*.vtp"))  # nothing written
    ao_panel = window.panels["AO field"]
    small = G.blob(2000, seed=5)
    with qtbot.waitSignal(window.jobs.finished, timeout=60_000):
        window.jobs.start_bake(small, "fresh", BakeSettings(lmax=2, mode="shadowed", rays=16))
    assert window.model.meshes[-1].name == "fresh"
    window.flush_panels()
    assert "fresh" in ao_panel.figure.axes[0].get_title()
    assert len(list((tmp_path / "cache").rglob("*.vtp"))) == 1


def test_several_meshes_and_lmax_limited_by_the_bake(window, small_baked, errors):
    low = bake(G.blob(1500, seed=2), 2, "unshadowed")
    window.model.add_mesh(MeshEntry("second", small_baked))
    assert len(window.view.meshes) == 2
    window.model.add_mesh(MeshEntry("low", low))  # baked at lmax 2: the scene drops to 2
    assert window.model.lmax == 2 and window.display_controls.lmax_box.maximum() == 2
    assert [c.lmax for c in window.view.meshes] == [2, 2, 2]
    # the model refuses more than every bake holds, asked directly (not via the spin box)
    with pytest.raises(ValueError, match=r"lmax must be in \[0, 2\]"):
        window.model.set_display(lmax=4)
    window.model.set_lmax(8)  # the clamping setter
    assert window.model.lmax == 2
    window.model.remove_mesh(2)
    assert window.display_controls.lmax_box.maximum() == 4 and len(window.view.meshes) == 2


def test_click_picks_a_mesh_and_its_vertex_rays(window, qtbot):
    win = window
    win.plotter.render()
    w, h = win.plotter.window_size
    index = win.interaction.pick(w // 2, h // 2)  # the blob sits in the middle
    assert index == 0 and win.model.picked_vertex is not None
    assert win.view._outline is not None
    samples = win.panels["Sample distribution"]
    samples.flush()
    assert samples.figure.axes[0].get_title().startswith(f"vertex {win.model.picked_vertex}")
    win.interaction.pick(2, 2)  # the sky
    assert win.model.selected is None and win.view._outline is None


def test_environment_trackball_mode_turns_the_environment(window, qtbot):
    win = window
    win.interaction.set_mode("environment")
    iren = win.interaction.iren
    iren.SetEventPosition(100, 100)
    iren.InvokeEvent("LeftButtonPressEvent")
    iren.SetEventPosition(160, 100)
    iren.InvokeEvent("MouseMoveEvent")
    iren.InvokeEvent("LeftButtonReleaseEvent")
    assert win.model.env_angles[0] == pytest.approx(30.0)
    assert win.light_controls.yaw.value() == 30
    win.interaction.set_mode("camera")


def test_moving_an_object_turns_its_light(window, qtbot):
    ctrl = window.view.meshes[0]
    world_light = ctrl._light_world.copy()
    window.flush_panels()
    assert window.panels["Rotation sparsity"].label.text().startswith("non-zero 25 of")
    ctrl.actor.RotateY(90.0)  # what the trackball-actor style does on a drag
    window.interaction._object_moved(None, None)
    np.testing.assert_allclose(ctrl.rotation[:, 0], [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(window.model.meshes[0].rotation, ctrl.rotation)
    np.testing.assert_allclose(ctrl._light_world, world_light)  # the world light stays
    window.flush_panels()  # the sparsity panel shows R_obj^T R_env now
    assert not window.panels["Rotation sparsity"].label.text().startswith("non-zero 25 of")
    ctrl.actor.SetOrientation(0.0, 0.0, 0.0)


def test_opening_a_shvis_bake_uses_it_as_it_is(window, small_baked, tmp_path):
    from shvis.bake import save_baked

    path = save_baked(small_baked, tmp_path / "blob.baked.vtp")
    jobs_before = len(window.jobs.running)
    opened = window.open_mesh(str(path))
    assert isinstance(opened, MeshEntry) and len(window.jobs.running) == jobs_before  # no bake
    assert window.model.meshes[-1].name == "blob"
    np.testing.assert_array_equal(
        window.model.meshes[-1].baked["sh_transfer"], small_baked["sh_transfer"]
    )


def test_mesh_import_options_reach_the_loader(window, tmp_path, errors, qtbot):
    inside_out = G.blob(800, seed=6)
    f = np.asarray(inside_out.regular_faces)[:, [0, 2, 1]]
    import pyvista as pv

    pv.PolyData(
        np.asarray(inside_out.points), np.hstack([np.full((len(f), 1), 3), f]).ravel()
    ).save(tmp_path / "inside_out.ply")
    window.import_actions[("orient", "keep")].trigger()
    assert window.import_options == {"orient": "keep", "up": "y"}
    for orient, said in (("keep", "wound inward"), ("auto", "right side out")):
        window.import_actions[("orient", orient)].trigger()
        with qtbot.waitSignal(window.jobs.finished, timeout=60_000):
            job = window.open_mesh(str(tmp_path / "inside_out.ply"))  # read in the job
        assert any(said in w for w in job.warnings), job.warnings
        assert said in window.log.messages[-1]  # the log dock has it
        assert any(said in w for w in window.model.meshes[-1].warnings)  # so does the mesh
        assert window.mesh_list.list.item(len(window.model.meshes) - 1).text().endswith("(!)")


def test_a_single_click_in_camera_mode_picks(window, qtbot):
    from PyQt5.QtCore import QPoint, Qt
    from PyQt5.QtTest import QTest

    win = window
    win.model.set_selected(None)
    win.interaction.set_mode("camera")
    win.plotter.render()
    renderer = win.plotter.renderer
    renderer.SetWorldPoint(*win.model.meshes[0].baked.center, 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()  # VTK: origin bottom left
    widget = win.plotter.interactor
    ratio = widget.devicePixelRatioF()
    at = QPoint(int(x / ratio), int(widget.height() - y / ratio))
    QTest.mousePress(widget, Qt.LeftButton, Qt.NoModifier, at)
    QTest.mouseRelease(widget, Qt.LeftButton, Qt.NoModifier, at)
    qtbot.waitUntil(lambda: win.model.selected == 0, timeout=2000)
    assert win.model.picked_vertex is not None and win.view._outline is not None


def display_point(win, world):
    renderer = win.plotter.renderer
    renderer.SetWorldPoint(*world, 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return int(x), int(y)


def drag(win, start, dx=40):
    iren = win.interaction.iren
    iren.SetEventPosition(*start)
    iren.InvokeEvent("LeftButtonPressEvent")
    for step in range(1, 4):
        iren.SetEventPosition(start[0] + step * dx // 3, start[1])
        iren.InvokeEvent("MouseMoveEvent")
    iren.InvokeEvent("LeftButtonReleaseEvent")


def middle_drag(win, start, end):
    """Press the middle button at ``start`` in *Move object* mode, move to ``end``, release."""
    win.interaction.set_mode("object")
    try:
        iren = win.interaction.iren
        iren.SetEventPosition(*start)
        iren.InvokeEvent("MiddleButtonPressEvent")
        iren.SetEventPosition(*end)
        iren.InvokeEvent("MouseMoveEvent")
        iren.InvokeEvent("MiddleButtonReleaseEvent")
    finally:
        win.interaction.set_mode("camera")


def test_move_object_turns_the_selected_mesh_only(window, small_baked):
    import pyvista as pv

    from shvis.bake import bake

    win = window
    moved = bake(G.blob(1500, seed=8).translate((3.0, 0.0, 0.0)), 2, "unshadowed")
    win.model.add_mesh(MeshEntry("right", moved))  # selected: index 1
    win.plotter.reset_camera()
    win.plotter.render()
    left_at = display_point(win, small_baked.center)
    right_at = display_point(win, moved.center)
    win.interaction.set_mode("object")
    try:
        drag(win, left_at)  # over the mesh that is not selected: nothing turns
        matrix = pv.array_from_vtkmatrix(win.view.meshes[0].actor.GetMatrix())
        assert np.allclose(matrix[:3, :3], np.eye(3))
        assert np.allclose(win.model.meshes[0].rotation, np.eye(3))
        assert np.allclose(win.model.meshes[1].rotation, np.eye(3))
        drag(win, right_at)  # over the selected one: it turns, its light with it
        assert not np.allclose(win.model.meshes[1].rotation, np.eye(3))
        assert np.allclose(win.model.meshes[0].rotation, np.eye(3))
        assert all(a.GetPickable() for c in win.view.meshes for a in c.actors())
    finally:
        win.interaction.set_mode("camera")


def test_a_middle_drag_moves_the_object_and_later_light_changes_keep_it_there(window):
    import pyvista as pv

    win = window
    win.plotter.render()
    at = display_point(win, win.model.meshes[0].baked.center)
    middle_drag(win, at, (at[0] + 40, at[1]))
    actor = win.view.meshes[0].actor
    moved = pv.array_from_vtkmatrix(actor.GetMatrix())[:3, 3]
    assert np.linalg.norm(moved) > 0.05
    win.model.set_env_angles(40.0, 0.0, 0.0)  # a light change re-places the actors
    win.model.set_display(exposure=-2.0)
    np.testing.assert_allclose(pv.array_from_vtkmatrix(actor.GetMatrix())[:3, 3], moved)


def test_the_sample_panel_says_what_the_bake_traced(window, small_baked):
    samples = window.panels["Sample distribution"]
    window.model.set_selected(0)
    samples.flush()
    assert samples.bake_label.text() == (
        "blob: 32 fibonacci rays per vertex (shadowed, lmax 4, seed 0)"
    )
    window.model.add_mesh(MeshEntry("closed", bake(G.blob(600, seed=9), 2, "unshadowed")))
    samples.flush()
    assert "unshadowed, no rays" in samples.bake_label.text()


def test_frame_selected_puts_its_bounds_in_view_and_reset_shows_all(window):
    win = window
    far = bake(G.blob(800, seed=10).translate((12.0, 0.0, 0.0)), 2, "unshadowed")
    win.model.add_mesh(MeshEntry("far", far))
    win.reset_camera()
    w, h = win.plotter.window_size

    def extent(mesh):
        corners = np.array(np.meshgrid(*np.reshape(mesh.bounds, (3, 2)))).reshape(3, -1).T
        xy = np.array([display_point(win, c) for c in corners])
        return xy.min(axis=0), xy.max(axis=0)

    for mesh in (win.model.meshes[0].baked, far):  # both inside after a reset
        lo, hi = extent(mesh)
        assert lo.min() >= -1 and hi[0] <= w + 1 and hi[1] <= h + 1
    win.model.set_selected(1)
    win.frame_selected()
    lo, hi = extent(far)
    assert lo.min() >= -1 and hi[0] <= w + 1 and hi[1] <= h + 1
    assert max((hi - lo) / np.array([w, h])) > 0.5  # and it fills the view


def test_the_mesh_list_selects_hides_and_removes(window, small_baked):
    win = window
    second = bake(G.blob(900, seed=11), 2, "unshadowed")
    win.model.add_mesh(MeshEntry("second", second))
    rows = win.mesh_list.list
    assert [rows.item(i).text() for i in range(rows.count())] == ["blob", "second"]
    assert rows.currentRow() == 1
    assert f"second: {second.n_points:,} vertices" in win.mesh_list.info.text()
    rows.setCurrentRow(0)
    assert win.model.selected == 0
    assert "bake: lmax 4, shadowed, 32 fibonacci rays" in win.mesh_list.info.text()
    win.model.set_selected(None)
    win.plotter.reset_camera()
    shown = view_pixels(win)
    from PyQt5.QtCore import Qt

    rows.item(0).setCheckState(Qt.Unchecked)  # hide the blob
    assert not win.model.meshes[0].visible and not win.view.meshes[0].actor.GetVisibility()
    hidden = view_pixels(win)
    assert (np.abs(hidden - shown).max(axis=2) > 10).mean() > 0.01  # the blob's pixels went
    rows.item(0).setCheckState(Qt.Checked)
    assert win.view.meshes[0].actor.GetVisibility()
    np.testing.assert_allclose(view_pixels(win), shown, atol=2)
    rows.setCurrentRow(1)
    win.mesh_list.buttons["Remove"].click()
    assert [m.name for m in win.model.meshes] == ["blob"] and rows.count() == 1


def test_a_second_mesh_is_framed_with_the_first(window):
    win = window
    far = bake(G.blob(800, seed=12).translate((20.0, 0.0, 0.0)), 2, "unshadowed")
    win.model.add_mesh(MeshEntry("far", far))
    w, h = win.plotter.window_size
    for mesh in win.model.meshes:
        x, y = display_point(win, mesh.baked.center)
        assert 0 <= x < w and 0 <= y < h, mesh.name


@pytest.mark.parametrize("size", [(420, 260), (260, 420)])
def test_the_lobes_panel_fits_every_lobe_and_labels_the_light(window, size):
    lobes = window.panels["Basis lobes"]
    dock = lobes.parentWidget()
    dock.setFloating(True)
    try:
        dock.resize(*size)
        window.model.remove_mesh(0)  # no bake bounds the band limit: the full pyramid
        window.model.set_display(lmax=6)
        lobes.flush()
        lobes.plotter.render()
        picture = np.asarray(lobes.plotter.screenshot(), int)
        border = np.concatenate(
            [
                picture[:2].reshape(-1, 3),
                picture[-2:].reshape(-1, 3),
                picture[:, :2].reshape(-1, 3),
                picture[:, -2:].reshape(-1, 3),
            ]
        )
        assert (border >= 250).all(), "a lobe touches the panel's edge"  # white margin
        texts = [a.GetText(corner) for a in lobes.plotter.renderer.GetViewProps()
                 if hasattr(a, "GetText") for corner in range(4)]  # fmt: skip
        assert any("environment" in (t or "") for t in texts), texts
    finally:
        dock.setFloating(False)


def test_quantity_views_get_a_legend_drawn_with_the_meshes_colours(window):
    from shvis.lighting.tonemap import diverging

    win = window
    win.model.set_display(mode="band:1", exposure=-1.0)
    bar = win.view.legend.actor
    assert bar is not None and bar.GetVisibility() and "band:1" in bar.GetTitle()
    table = bar.GetLookupTable()
    top = win.view.meshes[0].signed_top  # the mesh's own scale, not the exposure's
    assert table.GetRange() == pytest.approx((-top, top))
    for share in (-1.0, -0.25, 0.0, 0.65):  # the bar's colour = the mesh's colour for a value
        want = diverging(np.full((1, 3), share), 0.0)[0]
        rgb = [0.0, 0.0, 0.0]
        table.GetColor(share * top, rgb)
        np.testing.assert_allclose(rgb, want, atol=0.01)
    win.model.set_display(mode="ao")
    assert win.view.legend.title.startswith("AO")
    assert win.view.legend.actor.GetLookupTable().GetRange() == pytest.approx((0.0, 1.0))
    win.model.set_display(mode="sh_ao")
    assert win.view.legend.actor is None  # a picture: no legend
