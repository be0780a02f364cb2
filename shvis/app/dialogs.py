"""Dialogs of the workbench: bake settings and the bake progress with Cancel."""

from __future__ import annotations

import math

from PyQt5.QtCore import Qt
from PyQt5.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QProgressDialog,
    QSpinBox,
)

from shvis.bake.settings import MODES, SCHEMES, BakeSettings

#: The highest lmax the dialog offers (the bake itself refuses what does not fit).
DIALOG_MAX_LMAX = 20


class BakeSettingsDialog(QDialog):
    """Mode, lmax, rays and ray pattern for a bake."""

    def __init__(self, settings: BakeSettings | None = None, parent=None) -> None:
        super().__init__(parent)
        settings = settings or BakeSettings()
        self.setWindowTitle("Bake transfer")
        form = QFormLayout(self)
        self.mode = QComboBox()
        self.mode.addItems(MODES)
        self.mode.setCurrentText(settings.mode)
        self.lmax = QSpinBox()
        self.lmax.setRange(0, DIALOG_MAX_LMAX)
        self.lmax.setValue(settings.lmax)
        self.rays = QSpinBox()
        self.rays.setRange(1, 65536)
        self.rays.setValue(settings.rays)
        self.scheme = QComboBox()
        self.scheme.addItems(SCHEMES)
        self.scheme.setCurrentText(settings.scheme)
        form.addRow("mode", self.mode)
        form.addRow("lmax", self.lmax)
        form.addRow("rays per vertex", self.rays)
        form.addRow("ray pattern", self.scheme)
        buttons = QDialogButtonBox(QDialogButtonBox.Ok | QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)

    def settings(self) -> BakeSettings:
        """The chosen settings (checked)."""
        return BakeSettings(
            lmax=self.lmax.value(),
            mode=self.mode.currentText(),
            rays=self.rays.value(),
            scheme=self.scheme.currentText(),
        ).validate()


class BakeProgressDialog(QProgressDialog):
    """Vertices done, ETA, and a Cancel button wired to a bake (or other) job.

    ``verb`` names the work (``"Baking"``, ``"Tracing the reference of"``, ...).
    """

    def __init__(self, job, name: str, parent=None, verb: str = "Baking") -> None:
        super().__init__(f"{verb} {name} ...", "Cancel", 0, 1000, parent)
        self.setWindowTitle("Bake" if verb == "Baking" else verb.split()[0])
        self.verb = verb
        self.setWindowModality(Qt.NonModal)  # the view stays interactive
        self.setMinimumDuration(0)
        self.name = name
        self.job = job
        self.canceled.connect(job.cancel)
        job.progress.connect(self.on_progress)
        for signal in (job.succeeded, job.failed, job.cancelled):
            signal.connect(self.close)

    def on_progress(self, done: int, total: int, eta: float) -> None:
        """Show vertices done and the estimated time left."""
        self.setValue(int(1000 * done / max(total, 1)))
        eta_text = "" if math.isnan(eta) else f", about {eta:.0f} s left"
        self.setLabelText(f"{self.verb} {self.name}: {done:,} of {total:,} vertices{eta_text}")
