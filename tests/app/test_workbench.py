"""The workbench under Xvfb: panels, controls -> uniforms and pixels, errors, baking."""

import numpy as np
import pytest
from vtkmodules.vtkCommonCore import reference

from shvis.app.model import MeshEntry
from shvis.bake import generate as G
from tests.app.conftest import grab_array

PANELS = [
    "Basis lobes",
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
    window.exposure_box.setValue(-1.0)
    ctrl = window.view.meshes[0]
    assert uniform(ctrl, "shvisExposure") == pytest.approx(-1.0)
    brighter = view_pixels(window)
    assert brighter.mean() > before.mean() + 3
    window.lmax_box.setValue(2)
    assert window.model.lmax == 2 and window.view.meshes[0].lmax == 2
    window.mode_box.setCurrentText("ao")
    window.mode_box.activated.emit(0)
    window.flush_panels()
    assert window.model.display.mode == "ao"
    assert uniform(window.view.meshes[0], "shvisAoOnly") == 1.0
    assert window.panels["AO field"].ao_only.isChecked()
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
    window.yaw.setValue(120)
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


def test_bad_files_show_a_dialog_and_keep_the_scene(window, errors, tmp_path):
    (tmp_path / "bad.ply").write_text("not a ply")
    env_before, meshes_before = window.model.environment, list(window.model.meshes)
    assert window.open_mesh(str(tmp_path / "bad.ply")) is None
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
    job = window.start_bake(big, "big", {"lmax": 4, "mode": "shadowed", "rays": 512})
    qtbot.waitUntil(lambda: job.isRunning(), timeout=5000)
    job.cancel()
    with qtbot.waitSignal(window.bake_finished, timeout=60_000):
        pass
    job.wait()
    assert window.model.meshes == meshes_before
    assert not list((tmp_path / "cache").rglob("*.vtp"))  # nothing written
    ao_panel = window.panels["AO field"]
    small = G.blob(2000, seed=5)
    with qtbot.waitSignal(window.bake_finished, timeout=60_000):
        window.start_bake(small, "fresh", {"lmax": 2, "mode": "shadowed", "rays": 16})
    assert window.model.meshes[-1].name == "fresh"
    window.flush_panels()
    assert "fresh" in ao_panel.figure.axes[0].get_title()
    assert len(list((tmp_path / "cache").rglob("*.vtp"))) == 1


def test_several_meshes_and_lmax_limited_by_the_bake(window, small_baked):
    window.model.add_mesh(MeshEntry("second", small_baked))
    assert len(window.view.meshes) == 2
    window.lmax_box.setValue(8)  # the bakes stop at 4
    assert window.model.lmax == 4
