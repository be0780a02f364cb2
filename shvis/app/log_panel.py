"""The log dock: every warning and error the workbench met, with the time it came.

Mesh warnings (inside-out shells turned, degenerate faces, skipped VRML nodes), clamped
HDR pixels and refused changes land here and, in short, in the status bar -- never only
on a terminal the user may not have.
"""

from __future__ import annotations

import time

from PyQt5.QtWidgets import QPlainTextEdit, QVBoxLayout, QWidget

MAX_LINES = 2000


class LogPanel(QWidget):
    """A read-only, bounded list of timestamped messages."""

    title = "Log"

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.text = QPlainTextEdit()
        self.text.setReadOnly(True)
        self.text.setMaximumBlockCount(MAX_LINES)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.text)
        self.messages: list[str] = []

    def add(self, kind: str, message: str) -> None:
        """Append ``[HH:MM:SS] kind: message``."""
        line = f"[{time.strftime('%H:%M:%S')}] {kind}: {message}"
        self.messages.append(line)
        del self.messages[:-MAX_LINES]
        self.text.appendPlainText(line)
