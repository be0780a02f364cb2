"""Common parts of the panels: a matplotlib canvas and model-event bookkeeping."""

from __future__ import annotations

import warnings
from collections.abc import Callable

from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
from matplotlib.figure import Figure
from PyQt5.QtCore import QTimer, pyqtSignal
from PyQt5.QtWidgets import QLabel, QVBoxLayout, QWidget

from shvis.app.model import SceneModel


class Panel(QWidget):
    """A panel observing the model; :meth:`close` disconnects every event it joined.

    Model events only *schedule* a redraw: a burst of events (dragging the environment
    rotation) costs one redraw after ``REDRAW_DELAY_MS``, and hidden panels (a tab in the
    back) redraw when they are shown, so the 3-D view keeps its frame rate.

    A redraw that raises does not take the window down: the panel shows the reason in
    place of its plot and :attr:`failed` carries it to the window's log.
    """

    title = "panel"
    REDRAW_DELAY_MS = 150
    #: A redraw raised: ``"<title>: <reason>"`` (the window logs it).
    failed = pyqtSignal(str)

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
        self.failure = QLabel("")  # why the last redraw failed; hidden while none did
        self.failure.setWordWrap(True)
        self.failure.setStyleSheet("color: #b00000")
        self.failure.hide()
        self.layout().addWidget(self.failure)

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
        """:meth:`refresh`; what it raises is shown on the panel and sent by :attr:`failed`."""
        self._dirty = False
        try:
            self.refresh()
        except Exception as exc:  # any bug in a redraw: shown, never fatal
            reason = f"{type(exc).__name__}: {exc}"
            self.failure.setText(f"this panel could not be drawn: {reason}")
            self.failure.show()
            self.failed.emit(f"{self.title}: {reason}")
            return
        self.failure.hide()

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
        # a canvas laid out before its dock has room (start-up, a collapsed dock) cannot
        # apply the constrained layout; it is drawn again once shown: not news for the Log
        warnings.filterwarnings(
            "ignore", message="constrained_layout not applied", category=UserWarning
        )
        self.figure = Figure(figsize=figsize, dpi=80, layout="constrained")
        self.canvas = FigureCanvasQTAgg(self.figure)
        self.layout().addWidget(self.canvas)
