"""Dialogs of the workbench: bake settings and the bake progress with Cancel.

The settings dialog offers the limits a bake really has (lmax up to
:data:`~shvis.sh.conventions.MAX_LMAX`, 1 to :data:`~shvis.bake.settings.MAX_RAYS` rays);
a number out of range is refused where it is typed, and *OK* checks the whole bake
against the mesh (:meth:`~shvis.bake.settings.BakeSettings.validate`): what is refused is
said in the dialog, which stays open.
"""

from __future__ import annotations

import math

from PyQt5.QtCore import Qt
from PyQt5.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QLabel,
    QProgressDialog,
)

from shvis.app.spin_boxes import RangeSpinBox
from shvis.bake.settings import MAX_RAYS, MODES, SCHEMES, BakeSettings
from shvis.sh.conventions import MAX_LMAX


class BakeSettingsDialog(QDialog):
    """Mode, lmax, rays and ray pattern for a bake of a mesh of ``n_vertices``.

    :attr:`problem` shows why the last edit or *OK* was refused (empty while none was).
    """

    def __init__(
        self, settings: BakeSettings | None = None, parent=None, n_vertices: int | None = None
    ) -> None:
        super().__init__(parent)
        settings = settings or BakeSettings()
        self.n_vertices = n_vertices
        self.setWindowTitle("Bake transfer")
        form = QFormLayout(self)
        self.mode = QComboBox()
        self.mode.addItems(MODES)
        self.mode.setCurrentText(settings.mode)
        self.lmax = RangeSpinBox("lmax", 0, MAX_LMAX, settings.lmax)
        self.rays = RangeSpinBox("rays per vertex", 1, MAX_RAYS, settings.rays)
        self.problem = QLabel("")
        self.problem.setWordWrap(True)
        self.problem.setStyleSheet("color: #b00020")
        for box in (self.lmax, self.rays):
            box.refused.connect(self.problem.setText)
        self.scheme = QComboBox()
        self.scheme.addItems(SCHEMES)
        self.scheme.setCurrentText(settings.scheme)
        form.addRow("mode", self.mode)
        form.addRow("lmax", self.lmax)
        form.addRow("rays per vertex", self.rays)
        form.addRow("ray pattern", self.scheme)
        form.addRow(self.problem)
        buttons = QDialogButtonBox(QDialogButtonBox.Ok | QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)

    def settings(self) -> BakeSettings:
        """The chosen settings, checked against the mesh (``ValueError`` says why not)."""
        return BakeSettings(
            lmax=self.lmax.value(),
            mode=self.mode.currentText(),
            rays=self.rays.value(),
            scheme=self.scheme.currentText(),
        ).validate(self.n_vertices)

    def accept(self) -> None:
        """Close with *OK* unless an edit was just refused or the bake does not fit.

        A refused edit stops this *OK* only (it is said, the box shows its last value).
        """
        refusal = self.lmax.refusal or self.rays.refusal
        self.lmax.refusal = self.rays.refusal = None
        if refusal is None:
            try:
                self.settings()
            except ValueError as exc:
                refusal = str(exc)
        if refusal is not None:
            self.problem.setText(refusal)
            return
        super().accept()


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
