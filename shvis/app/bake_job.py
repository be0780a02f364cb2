"""Baking off the GUI thread, with progress, ETA and cancellation.

A :class:`BakeJob` runs :func:`shvis.bake.bake_cached` in a ``QThread`` (Embree releases
the GIL, so the view stays interactive). Cancelling raises ``BakeCancelled`` inside the
bake: nothing is written and the model keeps its old result.
"""

from __future__ import annotations

import time
from pathlib import Path

import pyvista as pv
from PyQt5.QtCore import QThread, pyqtSignal

from shvis.bake import BakeCancelled, bake_cached


class BakeJob(QThread):
    """One bake; signals carry the result or the reason it ended."""

    progress = pyqtSignal(int, int, float)  # done, total, eta seconds
    succeeded = pyqtSignal(object)  # the baked PolyData
    failed = pyqtSignal(str)
    cancelled = pyqtSignal()

    def __init__(self, mesh: pv.PolyData, cache_path: Path, settings: dict, parent=None) -> None:
        super().__init__(parent)
        self.mesh = mesh
        self.cache_path = Path(cache_path)
        self.settings = settings
        self._cancel = False

    def cancel(self) -> None:
        """Ask the bake to stop at its next chunk."""
        self._cancel = True

    def run(self) -> None:
        """Bake in this thread; exactly one of the result signals fires."""
        start = time.perf_counter()

        def progress(done: int, total: int) -> None:
            elapsed = time.perf_counter() - start
            eta = elapsed / done * (total - done) if done else float("nan")
            self.progress.emit(done, total, eta)

        try:
            baked, _ = bake_cached(
                self.mesh,
                self.cache_path,
                progress=progress,
                cancel=lambda: self._cancel,
                **self.settings,
            )
        except BakeCancelled:
            self.cancelled.emit()
        except Exception as exc:  # reported to the user in a dialog, never a crash
            self.failed.emit(f"{type(exc).__name__}: {exc}")
        else:
            self.succeeded.emit(baked)
