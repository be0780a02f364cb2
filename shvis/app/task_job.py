"""Long work besides baking off the GUI thread: a reference trace, a plan.

A :class:`TaskJob` runs ``work(progress, cancel)`` in a ``QThread`` and reports like a
:class:`~shvis.app.bake_job.BakeJob` (the same progress dialog serves both): ``progress``
is called with (done, total) by the work, ``cancel()`` tells it to stop, which it does by
raising :class:`~shvis.bake.BakeCancelled`. Exactly one of ``succeeded`` (with the result),
``failed`` (the message) or ``cancelled`` fires.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from PyQt5.QtCore import QThread, pyqtSignal

from shvis.bake import BakeCancelled


class TaskJob(QThread):
    """One piece of work with progress and cancellation."""

    progress = pyqtSignal(int, int, float)  # done, total, eta seconds
    succeeded = pyqtSignal(object)
    failed = pyqtSignal(str)
    cancelled = pyqtSignal()

    def __init__(self, work: Callable, name: str, parent=None) -> None:
        super().__init__(parent)
        self.work = work
        self.name = name
        self._cancel = False

    def cancel(self) -> None:
        """Ask the work to stop at its next check."""
        self._cancel = True

    def run(self) -> None:
        """Run the work in this thread; exactly one result signal fires."""
        start = time.perf_counter()

        def progress(done: int, total: int) -> None:
            elapsed = time.perf_counter() - start
            eta = elapsed / done * (total - done) if done else float("nan")
            self.progress.emit(done, total, eta)

        try:
            result = self.work(progress, lambda: self._cancel)
        except BakeCancelled:
            self.cancelled.emit()
        except (ValueError, OSError) as exc:
            self.failed.emit(str(exc))
        except Exception as exc:  # reported to the user in a dialog, never a crash
            self.failed.emit(f"{type(exc).__name__}: {exc}")
        else:
            self.succeeded.emit(result)
