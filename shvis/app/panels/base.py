"""Common parts of the panels: a matplotlib canvas and model-event bookkeeping."""

from __future__ import annotations

from collections.abc import Callable

from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
from matplotlib.figure import Figure
from PyQt5.QtWidgets import QVBoxLayout, QWidget

from shvis.app.model import SceneModel


class Panel(QWidget):
    """A panel observing the model; :meth:`close` disconnects every event it joined."""

    title = "panel"

    def __init__(self, model: SceneModel, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.model = model
        self._connections: list[tuple] = []
        self.setLayout(QVBoxLayout())
        self.layout().setContentsMargins(4, 4, 4, 4)

    def listen(self, *signals, slot: Callable[[], None] | None = None) -> None:
        """Call ``slot`` (default :meth:`refresh`) when any of the model ``signals`` fire."""
        slot = slot or self.refresh
        for name in signals:
            getattr(self.model.events, name).connect(slot)
            self._connections.append((name, slot))

    def refresh(self) -> None:
        """Redraw from the model."""

    def closeEvent(self, event) -> None:
        """Stop jobs, save the layout, release panels and plotters."""
        for name, slot in self._connections:
            getattr(self.model.events, name).disconnect(slot)
        self._connections.clear()
        super().closeEvent(event)


class PlotPanel(Panel):
    """A panel drawing with matplotlib."""

    def __init__(
        self, model: SceneModel, parent: QWidget | None = None, figsize=(4.0, 3.0)
    ) -> None:
        super().__init__(model, parent)
        self.figure = Figure(figsize=figsize, dpi=80, layout="constrained")
        self.canvas = FigureCanvasQTAgg(self.figure)
        self.layout().addWidget(self.canvas)
