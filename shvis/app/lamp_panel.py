"""The lamp dock: near lights -- a list of spheres and windows, on or off, where, how big.

Each lamp lights every mesh by the thesis' distance weighting (its SH seen from each
mesh's centre, weighted per vertex by ``(|c - o| / |c - p|)^(2 s)``, ``s`` the strength
shared by all lamps: 0 is the single-point environment) and is drawn as a glowing sphere,
which *Move object* mode drags. *Add* puts a new sphere lamp beside the last lamp, *Add
window* a square :class:`~shvis.lighting.local.RectLight` there facing down (a ceiling
soft box; *radius* is then its half-size), *Remove* takes the chosen one out; the boxes
edit the lamp chosen in the list (a window keeps its orientation). *lamps on* switches them
all (the list is kept while off). Positions are in world units; a number typed out of a
box's range is refused with a message (:attr:`LampPanel.refused`), never clamped. Changes go through
:meth:`shvis.app.model.SceneModel.set_lamps`; the dock follows the model's ``lamp`` event
(a lamp dragged in the view, or set from the API).
"""

from __future__ import annotations

import numpy as np
from PyQt5.QtCore import pyqtSignal
from PyQt5.QtWidgets import (
    QCheckBox,
    QFormLayout,
    QHBoxLayout,
    QListWidget,
    QPushButton,
    QWidget,
)

from shvis.app.model import SceneModel
from shvis.app.spin_boxes import RangeDoubleSpinBox
from shvis.lighting.local import NearLight, RectLight, SphereLight

#: Where a new lamp goes: beside the scene's meshes, up and to the right.
START = (1.6, 1.4, 0.6)
#: How far each added lamp sits from the one before it (world units).
STEP = (-1.0, 0.0, 0.8)
#: How far from the origin a lamp may be placed, per axis (world units): far beyond any
#: scene, since a drag of the lamp's sphere can carry it thousands of units out and the dock
#: must show where it went, not a clamped value.
POSITION_LIMIT = 1e8
#: The largest lamp radius the dock takes (world units).
RADIUS_LIMIT = 1e4


class LampPanel(QWidget):
    """Lamps on/off, the list of lamps, the chosen one's x y z, radius, radiance; strength."""

    title = "Lamp"
    #: A typed value refused: a title and the message saying the allowed range.
    refused = pyqtSignal(str, str)

    def __init__(self, model: SceneModel, parent=None) -> None:
        super().__init__(parent)
        self.model = model
        #: The lamps listed (kept while they are switched off).
        self.entries: list[NearLight] = []
        form = QFormLayout(self)
        self.on = QCheckBox("lamps on")
        form.addRow(self.on)
        self.list = QListWidget()
        self.list.setMaximumHeight(90)
        form.addRow(self.list)
        row = QHBoxLayout()
        self.add_button = QPushButton("Add")
        self.add_window_button = QPushButton("Add window")
        self.remove_button = QPushButton("Remove")
        row.addWidget(self.add_button)
        row.addWidget(self.add_window_button)
        row.addWidget(self.remove_button)
        form.addRow(row)
        self.on.setToolTip("Switch every lamp on or off (the list is kept)")
        self.add_button.setToolTip("A new sphere lamp beside the last one")
        self.add_window_button.setToolTip("A new square window lamp facing down (a soft box)")
        self.remove_button.setToolTip("Take the chosen lamp out")
        self.boxes: dict[str, RangeDoubleSpinBox] = {}
        for name, low, high, step, value in (
            ("x", -POSITION_LIMIT, POSITION_LIMIT, 0.1, START[0]),
            ("y", -POSITION_LIMIT, POSITION_LIMIT, 0.1, START[1]),
            ("z", -POSITION_LIMIT, POSITION_LIMIT, 0.1, START[2]),
            ("radius", 1e-4, RADIUS_LIMIT, 0.05, 0.25),
            ("radiance", 0.0, 1e9, 10.0, 200.0),
            ("strength", 0.0, 4.0, 0.25, 1.0),
        ):
            box = RangeDoubleSpinBox(f"lamp {name}", low, high, value, step)
            box.valueChanged.connect(lambda _=0.0: self.apply())
            box.refused.connect(lambda message: self.refused.emit("Lamp", message))
            form.addRow(name, box)
            self.boxes[name] = box
        self.boxes["strength"].setToolTip("0: the lamps as seen from each mesh's centre only")
        self.on.toggled.connect(lambda _=False: self.apply())
        self.add_button.clicked.connect(lambda _=False: self.add_lamp())
        self.add_window_button.clicked.connect(lambda _=False: self.add_lamp(window=True))
        self.remove_button.clicked.connect(lambda _=False: self.remove_lamp())
        self.list.currentRowChanged.connect(lambda _=0: self._show_chosen())
        model.events.lamp.connect(self.show_model)
        self.show_model()

    def lamp(self, like: NearLight | None = None) -> NearLight:
        """The lamp the boxes describe: a sphere, or a window oriented as ``like``."""
        b = self.boxes
        position = np.array([b["x"].value(), b["y"].value(), b["z"].value()])
        size, radiance = b["radius"].value(), [b["radiance"].value()] * 3
        if isinstance(like, RectLight):
            u, v = like.u / np.linalg.norm(like.u), like.v / np.linalg.norm(like.v)
            return RectLight(position, size * u, size * v, radiance)
        return SphereLight(position, size, radiance)

    def add_lamp(self, window: bool = False) -> None:
        """A new lamp (or window), a step from the last one (first at :data:`START`), chosen."""
        last = self.entries[-1] if self.entries else None
        position = np.asarray(START) if last is None else last.position + np.asarray(STEP)
        size, radiance = self.boxes["radius"].value(), [self.boxes["radiance"].value()] * 3
        if window:  # u x v points down: a ceiling light
            lamp = RectLight(position, [size, 0.0, 0.0], [0.0, 0.0, size], radiance)
        else:
            lamp = SphereLight(position, size, radiance)
        self.entries.append(lamp)
        self._block(True)
        self.on.setChecked(True)
        self._block(False)
        self._refill(len(self.entries) - 1)
        self.apply()

    def remove_lamp(self) -> None:
        """Take the chosen lamp out of the list (and the scene)."""
        row = self.list.currentRow()
        if 0 <= row < len(self.entries):
            del self.entries[row]
            self._refill(min(row, len(self.entries) - 1))
            self.apply()

    def apply(self) -> None:
        """The boxes into the chosen lamp, and the list (or nothing, when off) to the model.

        A lamp the scene cannot take (a mesh's point inside a sphere lamp) is refused with
        a message (:attr:`refused`); the model and the dock keep the lamps they had.
        """
        before = list(self.entries)
        if self.on.isChecked() and not self.entries:
            self.entries.append(self.lamp())
            self._refill(0)
        row = self.list.currentRow()
        if 0 <= row < len(self.entries):
            self.entries[row] = self.lamp(like=self.entries[row])
            self.list.item(row).setText(_label(row, self.entries[row]))
        lamps = tuple(self.entries) if self.on.isChecked() else ()
        try:
            self.model.set_lamps(lamps, self.boxes["strength"].value())
        except Exception as exc:  # an observer refused the lamps: the model went back
            cause = exc.__cause__ if exc.__cause__ is not None else exc
            if not isinstance(cause, ValueError):
                raise
            self.entries = before
            self.show_model()
            self.refused.emit("Lamp", f"the lamps were not changed: {cause}")

    def show_model(self) -> None:
        """Show the model's lamps (dragged in the view or set from the API); sends nothing."""
        if self.model.lamps:
            self.entries = list(self.model.lamps)
        self._block(True)
        try:
            self.on.setChecked(bool(self.model.lamps))
            self.boxes["strength"].setValue(self.model.lamp_strength)
        finally:
            self._block(False)
        row = self.list.currentRow()
        self._refill(row if 0 <= row < len(self.entries) else len(self.entries) - 1)

    def _refill(self, row: int) -> None:
        """The list rows from :attr:`entries`, ``row`` chosen, its values in the boxes."""
        self.list.blockSignals(True)
        try:
            self.list.clear()
            for k, lamp in enumerate(self.entries):
                self.list.addItem(_label(k, lamp))
            if 0 <= row < len(self.entries):
                self.list.setCurrentRow(row)
        finally:
            self.list.blockSignals(False)
        self.remove_button.setEnabled(bool(self.entries))
        self._show_chosen()

    def _show_chosen(self) -> None:
        row = self.list.currentRow()
        if not 0 <= row < len(self.entries):
            return
        lamp = self.entries[row]
        self._block(True)
        try:
            for name, value in zip("xyz", lamp.position, strict=True):
                self.boxes[name].setValue(float(value))
            size = np.linalg.norm(lamp.u) if isinstance(lamp, RectLight) else lamp.radius
            self.boxes["radius"].setValue(float(size))
            self.boxes["radiance"].setValue(float(lamp.radiance.mean()))
        finally:
            self._block(False)

    def _block(self, on: bool) -> None:
        for widget in (self.on, *self.boxes.values()):
            widget.blockSignals(on)


def _label(index: int, lamp: NearLight) -> str:
    x, y, z = lamp.position
    if isinstance(lamp, RectLight):
        what = f"window {2 * np.linalg.norm(lamp.u):.2g} x {2 * np.linalg.norm(lamp.v):.2g}"
    else:
        what = f"r {lamp.radius:g}"
    return f"lamp {index + 1}: ({x:.2f}, {y:.2f}, {z:.2f}) {what}"
