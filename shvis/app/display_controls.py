"""The workbench's display toolbars, bound two-way to the model (as napari's layer controls).

Contract: a :class:`ModelToolBar` takes the :class:`~shvis.app.model.SceneModel` it shows;
on the model's ``light``, ``display``, ``meshes`` and ``environment`` events every control
shows the model's value again, its own signals blocked meanwhile, so showing never writes
back. A control the user moves writes only through the model's setters:
:meth:`ModelToolBar.apply` for display settings (a refusal fires :attr:`~ModelToolBar.refused`
and the controls show the model's value again; a change taken fires
:attr:`~ModelToolBar.changed`), ``set_max_lights`` and ``set_env_angles`` for the rest.
Closing a toolbar disconnects it from the model.

:class:`DisplayControls` is the *Display* toolbar (mode, lmax, lights, EV, gamma,
tonemap); :class:`LightControls` the *Light* toolbar (SH scale, AO^k, environment yaw and
pitch). The window places them and adds its own actions (*Auto*) after the controls.
"""

from __future__ import annotations

from PyQt5.QtCore import Qt, pyqtSignal
from PyQt5.QtWidgets import QComboBox, QLabel, QSlider, QToolBar, QWidget

from shvis.app.model import MAX_LIGHTS, SceneModel
from shvis.app.spin_boxes import RangeDoubleSpinBox, RangeSpinBox
from shvis.lighting.tonemap import OPERATORS, SRGB
from shvis.shading.display import AUTO, PLAIN_MODES

#: Gamma box value standing for sRGB, AO^k box value standing for "auto".
GAMMA_SRGB_VALUE = 0.0
AO_AUTO_VALUE = -1.0
#: The model events after which the controls show the model again.
EVENTS = ("light", "display", "meshes", "environment")


class ModelToolBar(QToolBar):
    """A toolbar of labelled controls that show the model and write through its setters."""

    #: A display change the model refused: title and message for the user.
    refused = pyqtSignal(str, str)
    #: A display change made through :meth:`apply` that the model took.
    changed = pyqtSignal()

    def __init__(self, title: str, model: SceneModel, parent: QWidget | None = None) -> None:
        super().__init__(title, parent)
        self.model = model
        #: Every control of the toolbar, in the order shown.
        self.controls: tuple[QWidget, ...] = ()

    def _place(self, *labelled: tuple[str, QWidget]) -> None:
        """Add each control after its label; then follow the model and show it."""
        for label, widget in labelled:
            self.addWidget(QLabel(f" {label} "))
            self.addWidget(widget)
        self.controls = tuple(widget for _, widget in labelled)
        for widget in self.controls:  # a number typed out of range: said, not clamped
            if isinstance(widget, (RangeSpinBox, RangeDoubleSpinBox)):
                widget.refused.connect(lambda message: self.refused.emit("Display", message))
        for name in EVENTS:
            getattr(self.model.events, name).connect(self.show_model)
        self.show_model()

    def apply(self, **changes) -> bool:
        """Ask the model for a display change; on a refusal nothing changes (False)."""
        try:
            self.model.set_display(**changes)
        except ValueError as exc:
            self.refused.emit("Display", str(exc))
            self.show_model()
            return False
        self.changed.emit()
        return True

    def show_model(self) -> None:
        """Every control shows the model's value (whoever changed it); nothing is written."""
        for widget in self.controls:
            widget.blockSignals(True)
        try:
            self._show()
        finally:
            for widget in self.controls:
                widget.blockSignals(False)

    def _show(self) -> None:
        """Set the controls from the model (their signals are blocked)."""
        raise NotImplementedError

    def closeEvent(self, event) -> None:
        """Stop following the model."""
        for name in EVENTS:
            getattr(self.model.events, name).disconnect(self.show_model)
        super().closeEvent(event)


class DisplayControls(ModelToolBar):
    """Display mode, lmax, extracted lights, exposure, gamma and tonemap operator."""

    def __init__(self, model: SceneModel, parent: QWidget | None = None) -> None:
        super().__init__("Display", model, parent)
        self.setObjectName("DisplayToolbar")
        self.lmax_box = RangeSpinBox("lmax", 0, model.max_lmax, model.display.lmax)
        self.lmax_box.setToolTip("Bands used for shading, up to the lowest lmax baked")
        self.lmax_box.valueChanged.connect(lambda v: self.apply(lmax=v))
        self.exposure_box = RangeDoubleSpinBox("EV", -20.0, 20.0, model.display.exposure, 0.5)
        self.exposure_box.setMinimumWidth(  # the metered EV has two decimals: -2.52
            self.exposure_box.sizeHint().width()
            + self.exposure_box.fontMetrics().horizontalAdvance(".00")
        )
        self.exposure_box.setToolTip("Exposure in stops: colours times 2^EV before the tonemap")
        self.exposure_box.valueChanged.connect(lambda v: self.apply(exposure=v))
        self.gamma_box = RangeDoubleSpinBox("gamma", GAMMA_SRGB_VALUE, 4.0, GAMMA_SRGB_VALUE, 0.1)
        self.gamma_box.setSpecialValueText("sRGB")
        self.gamma_box.setToolTip("Output encoding: sRGB (at 0) or x^(1/gamma)")
        self.gamma_box.valueChanged.connect(
            lambda v: self.apply(gamma=SRGB if v <= GAMMA_SRGB_VALUE else v)
        )
        self.operator_box = QComboBox()
        self.operator_box.addItems(OPERATORS)
        self.operator_box.setToolTip("Tonemap operator: linear, Reinhard x/(1+x) or filmic")
        self.operator_box.currentTextChanged.connect(lambda t: self.apply(operator=t))
        self.mode_box = QComboBox()
        self.mode_box.setEditable(True)
        self.mode_box.activated.connect(lambda _: self.apply(mode=self.mode_box.currentText()))
        self.mode_box.lineEdit().returnPressed.connect(
            lambda: self.apply(mode=self.mode_box.currentText())
        )
        self.mode_box.setMinimumContentsLength(8)
        self.mode_box.setToolTip(
            "Display mode (View > Display mode: Alt+1 ... for "
            f"{', '.join(PLAIN_MODES)}); band:l and coeff:i may be typed"
        )
        self.lights_box = RangeSpinBox("lights", 0, MAX_LIGHTS, model.max_lights)
        self.lights_box.setSpecialValueText("none")
        self.lights_box.setToolTip("Suns and lamps taken out of the map as shadowed lights")
        self.lights_box.valueChanged.connect(self.model.set_max_lights)
        self._place(
            ("mode", self.mode_box),
            ("lmax", self.lmax_box),
            ("lights", self.lights_box),
            ("EV", self.exposure_box),
            ("gamma", self.gamma_box),
            ("tonemap", self.operator_box),
        )

    def _show(self) -> None:
        d = self.model.display
        modes = [*PLAIN_MODES, *(f"band:{band}" for band in range(d.lmax + 1))]
        if d.mode not in modes:
            modes.append(d.mode)
        self.lmax_box.setRange(0, self.model.max_lmax)
        self.lmax_box.setValue(d.lmax)
        self.exposure_box.setValue(d.exposure)
        self.gamma_box.setValue(GAMMA_SRGB_VALUE if d.gamma == SRGB else d.gamma)
        self.lights_box.setValue(self.model.max_lights)
        self.operator_box.setCurrentText(d.operator)
        self.operator_box.setEnabled(d.response is None)
        self.gamma_box.setEnabled(d.response is None)
        if [self.mode_box.itemText(i) for i in range(self.mode_box.count())] != modes:
            self.mode_box.clear()
            self.mode_box.addItems(modes)
        self.mode_box.setCurrentText(d.mode)


class LightControls(ModelToolBar):
    """SH scale, the AO exponent, and the environment's yaw and pitch (degrees)."""

    def __init__(self, model: SceneModel, parent: QWidget | None = None) -> None:
        super().__init__("Light", model, parent)
        self.setObjectName("LightToolbar")
        self.scale_box = RangeDoubleSpinBox("SH scale", 0.0, 100.0, model.display.sh_scale, 0.1)
        self.scale_box.setToolTip("SH scale s: the lit colour is s times albedo times T.L")
        self.scale_box.valueChanged.connect(lambda v: self.apply(sh_scale=v))
        self.ao_box = RangeDoubleSpinBox("AO^k", AO_AUTO_VALUE, 8.0, AO_AUTO_VALUE, 0.1)
        self.ao_box.setSpecialValueText("auto")
        self.ao_box.setToolTip(
            "AO exponent k of sh_ao and bent (auto: 1 for unshadowed+ao bakes, 0 otherwise)"
        )
        self.ao_box.valueChanged.connect(
            lambda v: self.apply(ao_exponent=AUTO if v <= AO_AUTO_VALUE else v)
        )
        self.yaw = QSlider(Qt.Horizontal)
        self.yaw.setRange(-180, 180)
        self.pitch = QSlider(Qt.Horizontal)
        self.pitch.setRange(-90, 90)
        self.yaw.setToolTip("Environment yaw, degrees (Rotate env mode drags it too)")
        self.pitch.setToolTip("Environment pitch, degrees (Rotate env mode drags it too)")
        for slider in (self.yaw, self.pitch):
            slider.setFixedWidth(90)
            slider.valueChanged.connect(
                lambda _: self.model.set_env_angles(
                    self.yaw.value(), self.pitch.value(), self.model.env_angles[2]
                )
            )
        self._place(
            ("SH scale", self.scale_box),
            ("AO^k", self.ao_box),
            ("yaw", self.yaw),
            ("pitch", self.pitch),
        )

    def _show(self) -> None:
        d = self.model.display
        yaw, pitch, _ = self.model.env_angles
        self.scale_box.setValue(d.sh_scale)
        self.ao_box.setValue(AO_AUTO_VALUE if d.ao_exponent == AUTO else d.ao_exponent)
        self.yaw.setValue(int(round(yaw)))
        self.pitch.setValue(int(round(pitch)))
