"""Every Python warning raised while the workbench runs, sent to its Log dock.

A :class:`WarningRelay` puts itself in front of :func:`warnings.showwarning` (the hook
Python calls for each warning its filters let through, in whatever thread it is raised):
each warning is still shown where it was before (the terminal) and is sent through
:attr:`WarningRelay.warned` as ``"Category: message"``. Qt queues a signal emitted in a
job's thread, so the Log gets the line on the GUI thread. :meth:`WarningRelay.uninstall`
puts the hook it found back.
"""

from __future__ import annotations

import warnings

from PyQt5.QtCore import QObject, pyqtSignal


class WarningRelay(QObject):
    """Forwards Python warnings to :attr:`warned` while installed."""

    #: A warning: ``"Category: message"``.
    warned = pyqtSignal(str)

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._previous = None
        self._hook = self._show  # one bound method, so that ``is`` finds it again

    def install(self) -> None:
        """Put the relay in front of the current :func:`warnings.showwarning`."""
        if warnings.showwarning is self._hook:
            return
        self._previous = warnings.showwarning
        warnings.showwarning = self._hook

    def uninstall(self) -> None:
        """Give :func:`warnings.showwarning` back the hook found at :meth:`install`."""
        if warnings.showwarning is self._hook:
            warnings.showwarning = self._previous
        self._previous = None

    def _show(self, message, category, filename, lineno, file=None, line=None) -> None:
        self.warned.emit(f"{category.__name__}: {message}")
        if self._previous is not None:
            self._previous(message, category, filename, lineno, file, line)
