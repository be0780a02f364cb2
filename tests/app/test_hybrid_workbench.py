"""The workbench's lights, error view, Accuracy panel and Auto button (real Qt, VTK, Embree)."""

import numpy as np

from shvis.bake.baked import settings_of
from shvis.sh.euler import euler_yaw_pitch_roll
from tests.app.test_workbench import view_pixels


def test_taking_the_sun_out_lights_every_mesh_and_turns_with_the_environment(window, qtbot):
    before = view_pixels(window)
    window.display_controls.lights_box.setValue(1)
    assert window.model.max_lights == 1
    ctrl = window.view.meshes[0]
    (light,) = ctrl.lights
    (model_light,) = window.model.lights()
    np.testing.assert_array_equal(light.direction, model_light.direction)
    # the residual's SH plus the shadowed sun: the same scene, drawn another way
    after = view_pixels(window)
    assert np.abs(after.astype(int) - before.astype(int)).mean() < 10
    window.light_controls.yaw.setValue(90)
    (turned,) = window.view.meshes[0].lights
    expected = euler_yaw_pitch_roll(90, 0, 0) @ window.model.split().lights[0].direction
    np.testing.assert_allclose(turned.direction, expected, atol=1e-12)
    window.display_controls.lights_box.setValue(0)
    assert window.view.meshes[0].lights == ()


def test_the_error_view_traces_a_reference_and_the_accuracy_panel_charts_it(window, qtbot):
    panel = window.panels["Accuracy"]
    window.display_controls.mode_box.setCurrentText("error")
    window.display_controls.mode_box.activated.emit(0)
    assert window.jobs.trace_reference(missing_only=True) is window.jobs.tracing  # no second trace
    with qtbot.waitSignal(window.jobs.tracing.succeeded, timeout=120_000):
        pass
    ctrl = window.view.meshes[0]
    assert ctrl.mode == "error" and window.view.legend.title == "error %"
    window.flush_panels()
    shown_mean, shown_p99 = panel.stats["shown"]
    assert np.isclose(shown_mean, ctrl.errors().mean())
    assert np.isclose(panel.stats["shown vertex"][0], ctrl.errors("vertex").mean())
    # the status bar shows the panel's figure: one error figure, not two
    window.update_status()
    status = window.status_label.text()
    assert f"error of what is shown: mean {shown_mean:.2%}, p99 {shown_p99:.2%}" in status
    assert "truncation" not in status
    pure_best, _ = panel.stats["pure SH"]
    hybrid_best, _ = panel.stats["1 light(s) + SH"]
    assert hybrid_best < pure_best  # under a sun the hybrid wins at its best lmax
    # turning the map makes the reference stale: the view falls back, the panel says so
    window.light_controls.yaw.setValue(40)
    assert window.view.meshes[0].mode == "sh_ao"
    window.flush_panels()
    assert panel.stats == {}
    window.update_status()
    assert "SH truncation alone" in window.status_label.text()  # says what it is, not more
    job = window.jobs.trace_reference()
    with qtbot.waitSignal(job.succeeded, timeout=120_000):
        pass
    assert window.view.meshes[0].mode == "error"


def test_auto_applies_the_cheapest_model_within_tol(window, qtbot):
    """The window applies what the plan chose (which candidate wins depends on measured
    times, so the plan is read from the job; tests/accuracy/test_plan.py checks plans)."""
    job = window.jobs.auto_plan()
    with qtbot.waitSignal(job.succeeded, timeout=120_000) as blocker:
        pass
    chosen = blocker.args[0]
    assert chosen.met  # 1 % is reachable on this blob under the sun sky
    expected = chosen.candidate
    with qtbot.waitSignal(window.jobs.finished, timeout=120_000):
        pass  # the re-bake with the chosen rays
    qtbot.waitUntil(lambda: window.model.lmax == expected.lmax, timeout=10_000)
    assert (window.model.max_lights > 0) == (expected.lights > 0)
    baked = settings_of(window.model.selected_mesh().baked)
    assert (baked.rays, baked.scheme) == (expected.rays, expected.scheme)


def test_auto_plans_for_the_target_beside_it_and_says_when_it_misses(window, qtbot):
    """The controls beside Auto set the plan's tol, metric and p99 (the plan carries them);
    an unreachable target is said in the status bar, the log (a warning) and a non-modal
    notice, and the most accurate model is applied."""
    from shvis.app.jobs import AutoTarget

    controls = window.auto_target
    controls.metric.setCurrentText("vertex")
    controls.tol.setValue(0.1)
    controls.p99.setValue(0.0)
    assert window.jobs.auto_target == AutoTarget(0.001, "vertex", None)
    assert "0.1 % vertex error" in window.auto_action.toolTip()
    job = window.jobs.auto_plan()
    with qtbot.waitSignal(job.succeeded, timeout=180_000) as blocker:
        pass
    result = blocker.args[0]
    assert (result.tol, result.metric, result.p99) == (0.001, "vertex", None)
    assert not result.met  # 0.1 % by the vertex metric is out of reach on this blob
    assert result.chosen.vertex_error == min(e.vertex_error for e in result.evaluations)
    assert "no model meets 0.1 % vertex error" in window.statusBar().currentMessage()
    assert window.auto_notice is not None and window.auto_notice.isVisible()
    assert not window.auto_notice.isModal()
    assert any("warning: Auto: no model meets" in line for line in window.log.messages)
    window.auto_notice.close()
    with qtbot.waitSignal(window.jobs.finished, timeout=120_000):
        pass  # the re-bake with the most accurate model's rays
    controls.p99.setValue(20.0)
    controls.metric.setCurrentText("mean")
    controls.tol.setValue(1.0)
    assert window.jobs.auto_target == AutoTarget(0.01, "mean", 0.2)
    assert "p99 20 %" in window.auto_action.toolTip()


def test_the_status_bar_says_where_the_light_rings_and_the_mode_marks_it(window, qtbot):
    """A point sun at lmax 2 rings on 29.06 % of directions (closed form); with the sun
    taken out as a light nothing rings; the ringing mode swaps in the CPU picture."""
    from shvis.lighting import synthetic as S
    from shvis.shading.display import RINGING_COLOR

    model = window.model
    model.set_environment((S.constant(0.0) + S.cap((0.3, 0.8, 0.5), 0.5, 1e5)).to_environment(256))
    model.set_lmax(2)
    window.update_status()
    text = window.status_label.text()
    assert "of directions ring negative at lmax 2: try --lights 1 or lmax 4" in text
    assert abs(float(text.split("| ")[-1].split(" %")[0]) - 29.06) < 1.0
    model.set_display(mode="ringing")
    ctrl = window.view.meshes[0]
    colours = ctrl._cpu_picture()
    assert (colours == RINGING_COLOR).all(axis=1).any()
    model.set_display(mode="sh_ao")
    model.set_max_lights(1)
    window.update_status()
    assert "ring negative" not in window.status_label.text()
