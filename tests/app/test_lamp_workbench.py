"""The lamp dock lights the meshes and is drawn where it is (real Qt, VTK)."""

import numpy as np
import pytest

from tests.app.test_workbench import view_pixels


def test_the_lamp_dock_places_a_lamp_that_lights_the_blob_and_moves(window):
    panel = window.lamp_panel
    before = view_pixels(window)
    panel.boxes["radiance"].setValue(400.0)
    panel.on.setChecked(True)
    (lamp,) = window.model.lamps
    assert window.view.meshes[0].lamps == (lamp,)
    assert len(window.view.lamp_actors) == 1
    lit = view_pixels(window)
    assert lit.mean() > before.mean() + 1  # brighter, and a glowing sphere
    panel.boxes["x"].setValue(-1.6)  # to the other side: the lit side follows
    np.testing.assert_allclose(window.model.lamps[0].position[0], -1.6)
    assert np.abs(view_pixels(window) - lit).mean() > 0.5
    panel.boxes["strength"].setValue(0.0)
    assert window.view.meshes[0].local_lightings()[0].strength == 0.0
    panel.on.setChecked(False)
    assert window.model.lamps == () and window.view.lamp_actors == []
    assert np.abs(view_pixels(window) - before).max() <= 2


def test_the_dock_adds_and_removes_lamps_each_drawn_and_lighting(window):
    panel = window.lamp_panel
    panel.boxes["radiance"].setValue(300.0)
    panel.add_button.click()  # the first lamp, at the start place, switched on
    one = view_pixels(window)
    panel.add_button.click()  # a second, a step from the first
    first, second = window.model.lamps
    assert panel.list.count() == 2 and panel.list.currentRow() == 1
    assert np.linalg.norm(second.position - first.position) > 0.5
    assert len(window.view.lamp_actors) == 2 and window.view.meshes[0].lamps == (first, second)
    two = view_pixels(window)
    assert two.mean() > one.mean() + 0.5  # more light
    panel.boxes["y"].setValue(-1.0)  # the boxes edit the chosen (second) lamp only
    assert window.model.lamps[0] is first and window.model.lamps[1].position[1] == -1.0
    panel.list.setCurrentRow(0)
    assert panel.boxes["x"].value() == pytest.approx(first.position[0])
    panel.remove_button.click()  # the first goes; the moved second stays
    (left,) = window.model.lamps
    assert left.position[1] == -1.0 and len(window.view.lamp_actors) == 1
    panel.on.setChecked(False)
    assert window.model.lamps == () and panel.list.count() == 1  # kept while off
    panel.on.setChecked(True)
    assert len(window.model.lamps) == 1


def test_the_mirror_box_gives_the_mesh_a_fresnel_layer_that_follows_the_map(window):
    before = view_pixels(window)
    window.mesh_list.mirror.setValue(0.9)
    entry = window.model.meshes[0]
    assert {m.f0 for m in entry.materials.values()} == {0.9}
    chrome = view_pixels(window)
    assert np.abs(chrome - before).mean() > 1
    ctrl = window.view.meshes[0]
    built = ctrl.actor
    window.light_controls.yaw.setValue(60)  # the same map turned: uniforms only, no new program
    assert ctrl.actor is built
    assert np.abs(view_pixels(window) - chrome).mean() > 0.2  # the reflection turned
    window.mesh_list.mirror.setValue(-0.01)
    assert window.model.meshes[0].materials == {}


def test_the_error_views_reference_holds_the_lamp_and_a_lamp_change_makes_it_stale(window, qtbot):
    job = window.jobs.trace_reference()
    with qtbot.waitSignal(job.succeeded, timeout=120_000):
        pass
    dark = window.model.reference(0).irradiance.mean()
    window.lamp_panel.boxes["radiance"].setValue(400.0)
    window.lamp_panel.on.setChecked(True)
    assert window.model.reference(0) is None  # traced without the lamp
    window.model.set_display(mode="error")
    assert window.view.meshes[0].mode == "sh_ao"  # a stale reference is never shown
    job = window.jobs.trace_reference()
    with qtbot.waitSignal(job.succeeded, timeout=120_000):
        pass
    assert window.model.reference(0).irradiance.mean() > dark * 1.05  # the lamp is in it
    assert window.view.meshes[0].mode == "error"
    window.lamp_panel.on.setChecked(False)
    assert window.view.meshes[0].mode == "sh_ao"


def test_the_dock_adds_a_window_drawn_as_its_rectangle(window):
    from shvis.lighting.local import RectLight

    panel = window.lamp_panel
    before = view_pixels(window)
    panel.boxes["radiance"].setValue(300.0)
    panel.add_window_button.click()
    (lamp,) = window.model.lamps
    assert isinstance(lamp, RectLight) and lamp.normal @ [0, -1, 0] == pytest.approx(1.0)
    x0, x1, y0, y1, z0, z1 = window.view.lamp_actors[0].GetBounds()
    assert y1 - y0 < 1e-6 and x1 - x0 == pytest.approx(2 * panel.boxes["radius"].value())
    assert view_pixels(window).mean() > before.mean() + 0.5  # it lights the blob from above
    panel.boxes["radius"].setValue(0.5)  # the half-size; the orientation stays
    (bigger,) = window.model.lamps
    assert isinstance(bigger, RectLight) and np.linalg.norm(bigger.u) == pytest.approx(0.5)
    np.testing.assert_allclose(bigger.normal, lamp.normal)
    assert "window 1 x 1" in panel.list.item(0).text()


def test_a_reference_traced_without_lamps_holds_again_when_the_lamps_go_off(window, qtbot):
    """Trace reference, Add a lamp, untick *lamps on*: the panel charts the reference again.

    The view dropped the reference from the mesh when the lamp came and never gave it back
    when the lamp went, though the model's reference held again: the Accuracy panel's
    redraw raised ``the error view needs a reference`` and the process died.
    """
    panel = window.panels["Accuracy"]
    errors = len(window.errors)
    panel.trace_button.click()
    with qtbot.waitSignal(window.jobs.tracing.succeeded, timeout=120_000):
        pass
    window.flush_panels()
    traced, _ = panel.stats["shown"]
    window.lamp_panel.add_button.click()
    window.flush_panels()
    assert panel.stats == {}  # stale with the lamp: the panel says so
    window.lamp_panel.on.setChecked(False)
    window.flush_panels()
    assert window.model.reference(0) is not None
    assert panel.stats["shown"][0] == pytest.approx(traced)
    assert len(window.errors) == errors


def test_every_panel_survives_every_state_the_model_reaches(window, qtbot):
    """Reference traced, error view, lamp added and off, lmax lowered, map turned (the
    reference dropped), the mesh removed: every panel redraws without a failure."""
    model = window.model
    errors = len(window.errors)

    def redraw_all() -> None:
        for panel in window.panels.values():
            panel.schedule_refresh()
        window.flush_panels()
        assert window.errors[errors:] == []
        assert not any(panel.failure.isVisible() for panel in window.panels.values())

    window.panels["Accuracy"].trace_button.click()
    with qtbot.waitSignal(window.jobs.tracing.succeeded, timeout=120_000):
        pass
    model.set_display(mode="error")
    redraw_all()
    window.lamp_panel.add_button.click()
    redraw_all()
    window.lamp_panel.on.setChecked(False)
    assert window.view.meshes[0].mode == "error"  # the reference holds again
    redraw_all()
    model.set_lmax(1)
    redraw_all()
    window.light_controls.yaw.setValue(30)
    assert model.reference(0) is None
    redraw_all()
    model.remove_mesh(0)
    redraw_all()


def test_a_panel_that_fails_to_redraw_says_so_and_the_window_logs_it(window, monkeypatch):
    panel = window.panels["Accuracy"]

    def broken() -> None:
        raise ValueError("a bug in a redraw")

    errors = len(window.errors)
    monkeypatch.setattr(panel, "refresh", broken)
    panel.schedule_refresh()
    window.flush_panels()
    assert window.errors[errors:] == ["Accuracy: ValueError: a bug in a redraw"]
    assert not panel.failure.isHidden() and "a bug in a redraw" in panel.failure.text()
    assert "a bug in a redraw" in window.log.text.toPlainText()
    monkeypatch.undo()
    panel.schedule_refresh()
    window.flush_panels()
    assert not panel.failure.isVisible()


def test_a_lamp_grown_over_the_mesh_is_refused_and_the_lamps_stay(window, errors):
    """Found by the fuzz: a radius typed so big that the blob lies inside the sphere lamp."""
    panel = window.lamp_panel
    panel.on.setChecked(True)
    (lamp,) = window.model.lamps
    points = window.model.meshes[0].baked.points
    radius = np.linalg.norm(points - lamp.position, axis=1).max() + 0.5  # all inside
    panel.boxes["radius"].setValue(float(radius))
    assert window.model.lamps == (lamp,)  # the scene keeps its lamp
    assert panel.entries == [lamp] and panel.boxes["radius"].value() == lamp.radius
    assert [title for title, _ in errors] == ["Lamp"]
    assert "inside the sphere light" in errors[0][1]
