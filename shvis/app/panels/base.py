"""Common parts of the panels: a matplotlib canvas and model-event bookkeeping."""

from __future__ import annotations

from collections.abc import Callable

from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
from matplotlib.figure import Figure
from PyQt5.QtCore import QTimer
from PyQt5.QtWidgets import QVBoxLayout, QWidget

from shvis.app.model import SceneModel


class Panel(QWidget):
    """A panel observing the model; :meth:`close` disconnects every event it joined.

    Model events only *schedule* a redraw: a burst of events (dragging the environment
    rotation) costs one redraw after ``REDRAW_DELAY_MS``, and hidden panels (a tab in the
    back) redraw when they are shown, so the 3-D view keeps its frame rate.
    """

    title = "panel"
    REDRAW_DELAY_MS = 150

    def __init__(self, model: SceneModel, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.model = model
        self._connections: list[tuple] = []
        self._dirty = False
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(self._redraw)
        self.setLayout(QVBoxLayout())
        self.layout().setContentsMargins(4, 4, 4, 4)

    def listen(self, *signals, slot: Callable[[], None] | None = None) -> None:
        """Schedule :meth:`refresh` (or call ``slot`` at once) when model ``signals`` fire."""
        slot = slot or self.schedule_refresh
        for name in signals:
            getattr(self.model.events, name).connect(slot)
            self._connections.append((name, slot))

    def schedule_refresh(self) -> None:
        """Redraw soon (coalescing bursts); hidden panels wait until they are shown."""
        self._dirty = True
        if self.isVisible():
            self._timer.start(self.REDRAW_DELAY_MS)

    def flush(self) -> None:
        """Redraw now if a redraw is pending (tests and screenshots call this)."""
        if self._dirty:
            self._timer.stop()
            self._redraw()

    def _redraw(self) -> None:
        self._dirty = False
        self.refresh()

    def showEvent(self, event) -> None:
        """Catch up on redraws missed while hidden."""
        super().showEvent(event)
        if self._dirty:
            self._timer.start(0)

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
