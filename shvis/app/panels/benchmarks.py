"""Speed-vs-accuracy panel: the committed ``shvis bench accuracy`` report, point by point.

The report is ``docs/benchmarks/accuracy.json``; the wheel carries it as
``shvis/benchmarks/accuracy.json`` (hatch force-include), so the panel finds it from any
working directory: the installed copy first, then the checkout's. Each scene of the
report (sun sky, overcast, night) is one chart: every light model the plan judged, its
cost (predicted bake seconds + 900 frames) against its mean irradiance error in per cent,
pure SH and the hybrid in their colours, the plan's choice starred.
"""

from __future__ import annotations

import importlib.resources
import json
from pathlib import Path

from PyQt5.QtWidgets import QComboBox, QLabel, QPushButton

from shvis.app.panels.base import PlotPanel

REPORT_NAME = "accuracy.json"
_CHECKOUT = Path(__file__).resolve().parents[3] / "docs" / "benchmarks" / REPORT_NAME


def packaged_report() -> Path:
    """Where the committed accuracy report is: the installed copy, else the checkout's."""
    packaged = importlib.resources.files("shvis").joinpath("benchmarks", REPORT_NAME)
    if packaged.is_file():
        return Path(str(packaged))
    return _CHECKOUT


def report_points(report: dict, scene: str) -> dict[str, list[tuple[float, float]]]:
    """``scene``'s points by family: ``(cost seconds, mean error %)`` of each model judged."""
    rows = report["scenes"][scene]
    lights = rows["lights_found"]
    families = {
        "pure SH": [c for c in rows["candidates"] if not c["lights"]],
        f"{lights} light(s) + SH": [c for c in rows["candidates"] if c["lights"]],
        "direct rays, no SH": rows.get("direct", []),
    }
    return {
        name: [(float(r["cost"]), 100.0 * float(r["mean"])) for r in found]
        for name, found in families.items()
        if found
    }


class BenchmarksPanel(PlotPanel):
    """The accuracy report's models of one scene: cost against error (module docstring)."""

    title = "Speed vs accuracy"

    def __init__(self, model, parent=None, report: Path | None = None) -> None:
        super().__init__(model, parent)
        self.report_path = report or packaged_report()
        self.report: dict = {}
        self.scene_box = QComboBox()
        self.scene_box.setToolTip("The report's scene charted")
        self.scene_box.currentTextChanged.connect(lambda _: self.refresh())
        self.layout().addWidget(self.scene_box)
        reload = QPushButton("reload report")
        reload.setToolTip(f"Read {self.report_path.name} again (shvis bench accuracy writes it)")
        reload.clicked.connect(self.load)
        self.layout().addWidget(reload)
        self.label = QLabel()
        self.label.setWordWrap(True)
        self.layout().addWidget(self.label)
        #: The points drawn, by family (what :meth:`refresh` plotted last).
        self.points: dict[str, list[tuple[float, float]]] = {}
        self.load()

    def load(self) -> None:
        """Read the report (a missing or bad file is said in the panel) and chart it."""
        try:
            self.report = json.loads(self.report_path.read_text())
            scenes = list(self.report["scenes"])
        except (OSError, ValueError, KeyError, TypeError) as exc:
            self.report, scenes = {}, []
            self.label.setText(f"cannot read the accuracy report {self.report_path}: {exc}")
        self.scene_box.blockSignals(True)
        self.scene_box.clear()
        self.scene_box.addItems(scenes)
        self.scene_box.blockSignals(False)
        self.refresh()

    def refresh(self) -> None:
        """Chart the chosen scene of the report."""
        self.figure.clear()
        ax = self.figure.add_subplot(111)
        scene = self.scene_box.currentText()
        if not self.report or not scene:
            self.points = {}
            ax.text(0.5, 0.5, "no accuracy report", ha="center", transform=ax.transAxes)
            self.canvas.draw_idle()
            return
        self.points = report_points(self.report, scene)
        for colour, (name, points) in zip(("C0", "C1", "C2"), self.points.items(), strict=False):
            ax.loglog(*zip(*points, strict=True), ".", color=colour, alpha=0.5, label=name)
        chosen = self.report["scenes"][scene]["chosen"]
        ax.loglog(chosen["cost"], 100 * chosen["mean"], "k*", ms=10, label="plan's choice")
        ax.set(
            xlabel="cost: bake + 900 frames (s)", ylabel="mean irradiance error (%)", title=scene
        )
        ax.legend(fontsize=6)
        machine = self.report.get("machine", {})
        self.label.setText(
            f"{self.report_path.name}: measured {machine.get('time', '?')} on "
            f"{machine.get('cpus', '?')} CPUs ({machine.get('cpu', '?')})"
        )
        self.canvas.draw_idle()
