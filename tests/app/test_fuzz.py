"""The seeded GUI fuzz: it works every control of the window, and it sees a crash."""

import pytest

from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.bench.fuzz import SCRIPTED, run_fuzz
from shvis.bench.fuzz_controls import discover
from shvis.mesh import generate as G

#: Controls the window has (README, the menus' and docks' code): the fuzz must find each.
KNOWN = (
    "menu:File/Open session...",
    "menu:File/Save session...",
    "menu:Edit/Undo",
    "menu:Edit/Redo",
    "menu:View/Trace reference (error view)",
    "menu:View/Lamp",
    "toolbar:Display/Auto",
    "dock:Accuracy/Trace reference",
    "dock:Accuracy/tab",
    "dock:Lamp/Add",
    "dock:Lamp/Add window",
    "dock:Lamp/lamps on",
    "dock:Meshes/F0",
    "dock:Meshes/glass",
)


@pytest.fixture
def small_window(window, qtbot):
    """The window at 760 x 480 with a 700-vertex blob: traces and frames cost per vertex and
    pixel. Its layout is put back after."""
    size, state = window.size(), window.saveState()
    window.resize(760, 480)
    window.model.replace_mesh(0, MeshEntry("small", bake(G.blob(700, seed=5), 4, "shadowed", 16)))
    qtbot.wait(50)
    yield window
    window.jobs.stop()
    window.restoreState(state)
    window.resize(size)
    window.set_import_options("auto", "y")
    window.mode_actions["camera"].trigger()


def test_seeded_fuzz_works_every_action_type_without_a_crash(small_window, tmp_path):
    names = {c.name for c in discover(small_window)}
    assert set(KNOWN) <= names, set(KNOWN) - names  # the controls are found by name
    report = run_fuzz(
        small_window, seed=7, scratch=tmp_path / "fuzz", cover_all=True, job_wait_s=0.5
    )
    assert not report.exceptions, "\n".join(f"{a}: {t}" for a, t in report.exceptions)
    assert set(report.actions) == set(SCRIPTED) | names  # each action type at least once
    assert report.error_messages > 0  # the bad files and typed values were refused, said
    assert len(report.rss_trace_mb) == len(report.actions)


def test_a_broken_panel_redraw_is_reported_as_that_actions_crash(
    small_window, tmp_path, monkeypatch
):
    panel = small_window.panels["Accuracy"]

    def broken():
        raise RuntimeError("deliberately broken redraw")

    monkeypatch.setattr(panel, "refresh", broken)
    report = run_fuzz(
        small_window,
        scratch=tmp_path / "fuzz",
        actions=["dock:Accuracy/tab", "toolbar:Display/EV"],
    )
    assert report.exceptions_per_type().get("toolbar:Display/EV", 0) >= 1
    assert all("deliberately broken redraw" in text for _, text in report.exceptions)


def test_an_exception_left_in_a_slot_is_reported_as_a_crash(small_window, tmp_path, monkeypatch):
    def broken(window=False):
        raise KeyError("deliberately broken slot")

    monkeypatch.setattr(small_window.lamp_panel, "add_lamp", broken)
    report = run_fuzz(small_window, scratch=tmp_path / "fuzz", actions=["dock:Lamp/Add"])
    assert [a for a, _ in report.exceptions] == ["dock:Lamp/Add"]
    assert "deliberately broken slot" in report.exceptions[0][1]


def test_an_unknown_action_is_refused_by_name(small_window, tmp_path):
    with pytest.raises(ValueError, match="no such fuzz action.*dock:Nope/x"):
        run_fuzz(small_window, scratch=tmp_path / "fuzz", actions=["dock:Nope/x"])
