"""What the workbench says: to whom a bake goes, bad maps named, every warning in the Log."""

import warnings

import numpy as np

from shvis.app.dialogs import BakeSettingsDialog
from shvis.app.model import MeshEntry
from shvis.bake.settings import BakeSettings
from shvis.lighting.hdr_io import write_exr
from shvis.mesh import generate as G


def test_bake_with_nothing_selected_takes_the_only_mesh_or_asks_for_a_choice(
    window, errors, small_baked, monkeypatch
):
    shown = []
    monkeypatch.setattr(
        BakeSettingsDialog, "exec_", lambda self: shown.append(self) or BakeSettingsDialog.Rejected
    )
    window.model.set_selected(None)  # a click on the background
    window.bake_dialog()
    assert errors == [] and [d.n_vertices for d in shown] == [small_baked.n_points]
    window.model.add_mesh(MeshEntry("second", small_baked))
    window.model.set_selected(None)
    window.bake_dialog()
    assert errors == [("Bake", "no mesh selected: select one in the mesh list")]
    assert window.mesh_list.info.text() == "no mesh selected: select one in the list"
    assert len(shown) == 1


def test_an_exr_that_is_no_environment_is_named_without_a_made_up_option(window, errors, tmp_path):
    path = tmp_path / "render.exr"
    write_exr(path, np.ones((36, 64, 3), np.float32))  # a 16:9 picture, no map layout
    assert not window.open_environment(str(path))
    ((title, text),) = errors
    assert title == "Cannot open environment" and text.startswith(f"{path}: ")
    assert "64 x 36" in text and "not an environment map" in text
    assert "layout=" not in text  # no front end has such an option


def test_warnings_of_a_load_a_job_and_a_cancelled_bake_reach_the_log(window, qtbot, tmp_path):
    log = window.log.messages
    data = np.ones((32, 64, 3), np.float32)
    data[3, 5, 1] = np.nan
    write_exr(tmp_path / "nan.exr", data)
    assert window.open_environment(str(tmp_path / "nan.exr"))
    assert any("clamped 1 NaN" in x and x.split("] ")[1].startswith("warning: ") for x in log[-20:])
    # pytest records each test's warnings with its own hook: the window's relay goes in
    # front of that one, as it does of Python's own when the window opens
    window.warning_relay.install()
    try:

        def work(progress, cancel):
            warnings.warn("a warning from the job's thread", UserWarning, stacklevel=1)

        with qtbot.waitSignal(window.jobs.finished, timeout=10_000):
            window.jobs.start_task(work, "blob", "Testing")
        # other warnings (a panel's layout, say) may be logged after it: any recent line
        qtbot.waitUntil(
            lambda: any("UserWarning: a warning from the job's thread" in x for x in log[-20:])
        )
    finally:
        window.warning_relay.uninstall()
    job = window.jobs.start_bake(
        G.blob(20_000, seed=3), "big", BakeSettings(lmax=4, mode="shadowed", rays=4096)
    )
    qtbot.waitUntil(job.isRunning, timeout=5000)
    with qtbot.waitSignal(window.jobs.finished, timeout=60_000):
        job.cancel()
    cancelled = "warning: bake of big cancelled: nothing written, scene unchanged"
    assert any(x.endswith(cancelled) for x in log[-20:])
