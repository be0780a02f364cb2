"""The *Speed vs accuracy* panel charts the committed accuracy report from any directory."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np

from shvis.app.model import SceneModel
from shvis.app.panels.benchmarks import REPORT_NAME, BenchmarksPanel

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "docs" / "benchmarks" / "accuracy.json"


def test_the_panel_finds_the_report_from_another_directory(tmp_path):
    code = "from shvis.app.panels.benchmarks import packaged_report as p; print(p())"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    assert (tmp_path / out.stdout.strip()).samefile(COMMITTED)  # a relative path: from there


def test_the_wheel_carries_the_report_where_the_panel_looks():
    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["hatch"]["build"]
    included = wheel["targets"]["wheel"]["force-include"]
    assert included["docs/benchmarks/accuracy.json"] == f"shvis/benchmarks/{REPORT_NAME}"


def test_the_panel_draws_every_point_of_the_report(qapp, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing of the report here
    panel = BenchmarksPanel(SceneModel())
    report = json.loads(COMMITTED.read_text())
    assert [panel.scene_box.itemText(i) for i in range(panel.scene_box.count())] == list(
        report["scenes"]
    )
    for scene, rows in report["scenes"].items():
        panel.scene_box.setCurrentText(scene)
        ax = panel.figure.axes[0]
        drawn = {line.get_label(): np.column_stack(line.get_data()) for line in ax.lines}
        pure = [(c["cost"], 100 * c["mean"]) for c in rows["candidates"] if not c["lights"]]
        hybrid = [(c["cost"], 100 * c["mean"]) for c in rows["candidates"] if c["lights"]]
        np.testing.assert_allclose(drawn["pure SH"], pure)
        if hybrid:
            np.testing.assert_allclose(drawn[f"{rows['lights_found']} light(s) + SH"], hybrid)
        star = drawn["plan's choice"][0]
        np.testing.assert_allclose(star, [rows["chosen"]["cost"], 100 * rows["chosen"]["mean"]])
        assert ax.get_ylabel() == "mean irradiance error (%)" and "(s)" in ax.get_xlabel()
    panel.close()


def test_a_missing_report_is_said_in_the_panel(qapp, tmp_path):
    panel = BenchmarksPanel(SceneModel(), report=tmp_path / "nowhere.json")
    assert "cannot read the accuracy report" in panel.label.text()
    assert panel.points == {}
    panel.close()
