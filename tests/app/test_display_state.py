"""The workbench's one display state: round trips, lmax changes, the toolbar as a view of
it, lmax-0 bakes, transactional changes, and a seeded random-interaction run."""

import numpy as np
import pytest

from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.bake.settings import BakeSettings
from shvis.lighting.tonemap import SRGB
from shvis.mesh import generate as G
from shvis.shading.display import AUTO


def pixels(window):
    window.plotter.render()
    return np.asarray(window.plotter.screenshot(), int)


@pytest.fixture(scope="module")
def ao_baked():
    return bake(G.blob(3000, seed=1), 4, "unshadowed+ao", 32)


@pytest.fixture
def ao_window(window, ao_baked):
    window.model.remove_mesh(0)
    window.model.add_mesh(MeshEntry("ao", ao_baked))
    window.model.set_selected(None)
    return window


def test_gamma_srgb_to_22_and_back_returns_mesh_and_sky_to_the_same_pixels(ao_window):
    win = ao_window
    start = pixels(win)
    win.display_controls.gamma_box.setValue(2.2)
    assert win.model.display.gamma == 2.2
    changed = pixels(win)
    win.display_controls.gamma_box.setValue(0.0)  # the box's "sRGB"
    assert win.model.display.gamma == SRGB
    back = pixels(win)
    assert np.abs(changed - start).mean() > 0.5  # mesh and sky both moved
    np.testing.assert_array_equal(back, start)


def test_ao_exponent_auto_to_2_and_back(ao_window):
    win = ao_window
    start = pixels(win)
    win.light_controls.ao_box.setValue(2.0)
    assert win.view.meshes[0].shown.ao_exponent == 2.0
    squared = pixels(win)
    win.light_controls.ao_box.setValue(-1.0)  # "auto": 1 for an unshadowed+ao bake
    assert win.model.display.ao_exponent == AUTO
    assert win.view.meshes[0].shown.ao_exponent == 1.0
    assert (np.abs(squared - start).max(axis=2) > 3).sum() > 100  # the cavities darkened
    np.testing.assert_array_equal(pixels(win), start)


def test_an_lmax_change_keeps_ao_exponent_albedo_and_scale(ao_window):
    win = ao_window
    win.model.set_display(ao_exponent=2.0, albedo=(0.5, 0.7, 0.9), sh_scale=1.3, exposure=-2.0)
    before = pixels(win)
    win.display_controls.lmax_box.setValue(2)
    ctrl = win.view.meshes[0]
    assert ctrl.lmax == 2
    assert ctrl.shown.ao_exponent == 2.0 and ctrl.shown.albedo == (0.5, 0.7, 0.9)
    assert ctrl.shown.sh_scale == 1.3 and ctrl.shown.exposure == -2.0
    win.display_controls.lmax_box.setValue(4)
    assert win.view.meshes[0].lmax == 4
    np.testing.assert_array_equal(pixels(win), before)


def test_every_toolbar_control_shows_what_the_api_set(window):
    win, model = window, window.model
    model.set_display(
        lmax=2,
        exposure=1.25,
        gamma=1.8,
        operator="filmic",
        mode="band:1",
        sh_scale=0.75,
        ao_exponent=2.0,
    )
    model.set_env_angles(30.0, -20.0, 0.0)
    assert win.display_controls.lmax_box.value() == 2
    assert win.display_controls.exposure_box.value() == pytest.approx(1.25)
    assert win.display_controls.gamma_box.value() == pytest.approx(1.8)
    assert win.display_controls.operator_box.currentText() == "filmic"
    assert win.display_controls.mode_box.currentText() == "band:1"
    assert win.light_controls.scale_box.value() == pytest.approx(0.75)
    assert win.light_controls.ao_box.value() == pytest.approx(2.0)
    assert (win.light_controls.yaw.value(), win.light_controls.pitch.value()) == (30, -20)
    model.set_display(gamma=SRGB, ao_exponent=AUTO)
    assert (
        win.display_controls.gamma_box.text() == "sRGB"
        and win.light_controls.ao_box.text() == "auto"
    )
    # and a refused value leaves both model and toolbar as they were
    with pytest.raises(ValueError):
        model.set_display(mode="band:7")
    assert win.display_controls.mode_box.currentText() == "band:1"


def test_an_lmax_0_bake_joins_the_scene_and_everything_still_works(window, qtbot):
    win = window
    with qtbot.waitSignal(win.jobs.finished, timeout=60_000):
        win.jobs.start_bake(
            G.blob(800, seed=3), "l0", BakeSettings(lmax=0, mode="shadowed", rays=16)
        )
    assert win.model.meshes[-1].lmax == 0 and win.model.lmax == 0
    assert [c.lmax for c in win.view.meshes] == [0, 0]
    for change in ({"exposure": -1.0}, {"mode": "bent"}, {"mode": "band:0"}, {"gamma": 2.0}):
        win.model.set_display(**change)
    win.light_controls.yaw.setValue(45)
    win.model.remove_mesh(1)
    win.display_controls.lmax_box.setValue(3)
    assert win.model.lmax == 3 and win.view.meshes[0].lmax == 3


def test_a_failing_observer_leaves_the_model_as_it_was(window):
    model = window.model
    meshes, display = list(model.meshes), model.display

    def broken():
        raise RuntimeError("observer failed")

    model.events.meshes.connect(broken)
    try:
        with pytest.raises(Exception, match="observer failed"):
            model.add_mesh(MeshEntry("x", bake(G.blob(500, seed=4), 2, "unshadowed")))
    finally:
        model.events.meshes.disconnect(broken)
    assert model.meshes == meshes and model.display == display  # lmax was not lowered
    assert len(window.view.meshes) == len(meshes)  # the view went back too
    with pytest.raises(ValueError, match="sh_transfer"):
        MeshEntry("raw", G.blob(500, seed=4))  # refused before it joins


def test_each_new_environment_is_metered_until_the_user_sets_an_exposure():
    from shvis.app.model import SceneModel
    from shvis.lighting import synthetic as S

    model = SceneModel()
    model.set_environment(S.constant(1.0).to_environment(64))
    assert model.display.exposure == pytest.approx(np.log2(0.18), abs=0.01)  # albedo 1
    model.set_environment(S.constant(4.0).to_environment(64))
    assert model.display.exposure == pytest.approx(np.log2(0.18) - 2, abs=0.01)
    model.set_display(exposure=-1.0)
    model.set_environment(S.constant(1.0).to_environment(64))
    assert model.display.exposure == -1.0 and not model.auto_exposure
