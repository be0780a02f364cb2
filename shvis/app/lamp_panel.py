"""The lamp dock: one near sphere light -- on or off, where, how big, how bright.

The lamp lights every mesh by the thesis' distance weighting (its SH seen from each
mesh's centre, weighted per vertex by ``(|c - o| / |c - p|)^(2 s)``, ``s`` the strength:
0 is the single-point environment) and is drawn as a glowing sphere. Positions are in
world units. Changes go through :meth:`shvis.app.model.SceneModel.set_lamp`.
"""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QCheckBox, QDoubleSpinBox, QFormLayout, QWidget

from shvis.app.model import SceneModel
from shvis.lighting.local import SphereLight

#: Where a new lamp goes: beside the scene's meshes, up and to the right.
START = (1.6, 1.4, 0.6)


class LampPanel(QWidget):
    """Lamp on/off, position x y z, radius, radiance and weighting strength."""

    title = "Lamp"

    def __init__(self, model: SceneModel, parent=None) -> None:
        super().__init__(parent)
        self.model = model
        form = QFormLayout(self)
        self.on = QCheckBox("lamp on")
        form.addRow(self.on)
        self.boxes: dict[str, QDoubleSpinBox] = {}
        for name, low, high, step, value in (
            ("x", -100.0, 100.0, 0.1, START[0]),
            ("y", -100.0, 100.0, 0.1, START[1]),
            ("z", -100.0, 100.0, 0.1, START[2]),
            ("radius", 0.01, 50.0, 0.05, 0.25),
            ("radiance", 0.0, 1e6, 10.0, 200.0),
            ("strength", 0.0, 4.0, 0.25, 1.0),
        ):
            box = QDoubleSpinBox()
            box.setRange(low, high)
            box.setSingleStep(step)
            box.setDecimals(2)
            box.setValue(value)
            box.valueChanged.connect(lambda _=0.0: self.apply())
            form.addRow(name, box)
            self.boxes[name] = box
        self.boxes["strength"].setToolTip("0: the lamp as seen from each mesh's centre only")
        self.on.toggled.connect(lambda _=False: self.apply())
        model.events.lamp.connect(self.show_model)
        self.show_model()

    def lamp(self) -> SphereLight | None:
        """The lamp the controls describe (None when off)."""
        if not self.on.isChecked():
            return None
        b = self.boxes
        position = np.array([b["x"].value(), b["y"].value(), b["z"].value()])
        return SphereLight(position, b["radius"].value(), [b["radiance"].value()] * 3)

    def show_model(self) -> None:
        """Show the model's lamp (set from the API or dragged in the view) without re-sending."""
        lamp = self.model.lamp
        widgets = [self.on, *self.boxes.values()]
        for w in widgets:
            w.blockSignals(True)
        try:
            self.on.setChecked(lamp is not None)
            if lamp is not None:
                for name, value in zip("xyz", lamp.position, strict=True):
                    self.boxes[name].setValue(float(value))
                self.boxes["radius"].setValue(lamp.radius)
                self.boxes["radiance"].setValue(float(lamp.radiance.mean()))
            self.boxes["strength"].setValue(self.model.lamp_strength)
        finally:
            for w in widgets:
                w.blockSignals(False)

    def apply(self) -> None:
        """Send the controls to the model (a lamp inside a mesh is the user's business)."""
        self.model.set_lamp(self.lamp(), self.boxes["strength"].value())
