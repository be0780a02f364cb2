"""Speed-vs-accuracy panel: the charts of the latest ``shvis bench`` runs."""

from __future__ import annotations

from pathlib import Path

from PyQt5.QtCore import Qt
from PyQt5.QtGui import QPixmap
from PyQt5.QtWidgets import QLabel, QPushButton, QScrollArea, QVBoxLayout, QWidget

from shvis.app.panels.base import Panel

RESULTS = Path("bench") / "results"


class BenchmarksPanel(Panel):
    """Every PNG chart in ``bench/results`` (run ``shvis bench all`` to fill it)."""

    title = "Speed vs accuracy"

    def __init__(self, model, parent=None, results: Path = RESULTS) -> None:
        super().__init__(model, parent)
        self.results = results
        reload = QPushButton("reload charts")
        reload.setToolTip(f"Read the charts in {RESULTS} again (shvis bench writes them)")
        reload.clicked.connect(self.refresh)
        self.layout().addWidget(reload)
        self.scroll = QScrollArea()
        self.scroll.setWidgetResizable(True)
        self.layout().addWidget(self.scroll)
        self.refresh()

    def refresh(self) -> None:
        """Redraw from the model."""
        inner = QWidget()
        inner.setLayout(QVBoxLayout())
        charts = sorted(self.results.glob("*.png")) if self.results.is_dir() else []
        for path in charts:
            label = QLabel()
            label.setPixmap(QPixmap(str(path)).scaledToWidth(420, Qt.SmoothTransformation))
            inner.layout().addWidget(QLabel(path.name))
            inner.layout().addWidget(label)
        if not charts:
            inner.layout().addWidget(
                QLabel(f"no charts in {self.results}/ yet:\nrun `shvis bench all`")
            )
        self.scroll.setWidget(inner)
