"""The lamp dock lights the meshes and is drawn where it is (real Qt, VTK)."""

import numpy as np

from tests.app.test_workbench import view_pixels


def test_the_lamp_dock_places_a_lamp_that_lights_the_blob_and_moves(window):
    panel = window.lamp_panel
    before = view_pixels(window)
    panel.boxes["radiance"].setValue(400.0)
    panel.on.setChecked(True)
    lamp = window.model.lamp
    assert lamp is not None and window.view.meshes[0].lamp is lamp
    assert window.view._lamp_actor is not None
    lit = view_pixels(window)
    assert lit.mean() > before.mean() + 1  # brighter, and a glowing sphere
    panel.boxes["x"].setValue(-1.6)  # to the other side: the lit side follows
    moved = window.model.lamp
    np.testing.assert_allclose(moved.position[0], -1.6)
    assert np.abs(view_pixels(window) - lit).mean() > 0.5
    panel.boxes["strength"].setValue(0.0)
    assert window.view.meshes[0].local_lighting().strength == 0.0
    panel.on.setChecked(False)
    assert window.model.lamp is None and window.view._lamp_actor is None
    assert np.abs(view_pixels(window) - before).max() <= 2


def test_the_mirror_box_gives_the_mesh_a_fresnel_layer_that_follows_the_map(window):
    before = view_pixels(window)
    window.mesh_list.mirror.setValue(0.9)
    entry = window.model.meshes[0]
    assert {m.f0 for m in entry.materials.values()} == {0.9}
    chrome = view_pixels(window)
    assert np.abs(chrome - before).mean() > 1
    ctrl = window.view.meshes[0]
    built = ctrl.actor
    window.yaw.setValue(60)  # the same map turned: uniforms only, no new program
    assert ctrl.actor is built
    assert np.abs(view_pixels(window) - chrome).mean() > 0.2  # the reflection turned
    window.mesh_list.mirror.setValue(-0.01)
    assert window.model.meshes[0].materials == {}


def test_the_error_views_reference_holds_the_lamp_and_a_lamp_change_makes_it_stale(window, qtbot):
    job = window.trace_reference()
    with qtbot.waitSignal(job.succeeded, timeout=120_000):
        pass
    dark = window.model.reference(0).irradiance.mean()
    window.lamp_panel.boxes["radiance"].setValue(400.0)
    window.lamp_panel.on.setChecked(True)
    assert window.model.reference(0) is None  # traced without the lamp
    window.model.set_display(mode="error")
    assert window.view.meshes[0].mode == "sh_ao"  # a stale reference is never shown
    job = window.trace_reference()
    with qtbot.waitSignal(job.succeeded, timeout=120_000):
        pass
    assert window.model.reference(0).irradiance.mean() > dark * 1.05  # the lamp is in it
    assert window.view.meshes[0].mode == "error"
    window.lamp_panel.on.setChecked(False)
    assert window.view.meshes[0].mode == "sh_ao"
