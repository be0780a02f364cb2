"""The *Auto* button's target beside it: the error it plans for, by which metric, and a p99.

Three controls -- ``tol`` (% of the metric's mean error), the metric (``mean`` or
``vertex``, :class:`~shvis.accuracy.metric.Metric`) and an optional bound on the metric's
99th percentile (0 = none) -- that make an :class:`~shvis.app.jobs.AutoTarget`.
Values the spin boxes cannot hold are not clamped silently: the boxes' ranges are the
plan's own (``tol`` in (0, 100) %).
"""

from __future__ import annotations

from PyQt5.QtCore import pyqtSignal
from PyQt5.QtWidgets import QComboBox, QDoubleSpinBox, QHBoxLayout, QLabel, QWidget

from shvis.accuracy.metric import METRICS, P99_SAMPLE, VERTEX_FLOOR, Metric
from shvis.app.jobs import AutoTarget


class AutoTargetControls(QWidget):
    """``tol`` / metric / p99 of the *Auto* plan; :attr:`changed` carries the new target."""

    changed = pyqtSignal(object)

    def __init__(self, target: AutoTarget, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        self.tol = QDoubleSpinBox()
        self.tol.setRange(0.1, 99.0)
        self.tol.setDecimals(1)
        self.tol.setSingleStep(0.5)
        self.tol.setSuffix(" %")
        self.tol.setValue(target.tol * 100)
        self.tol.setToolTip("Auto's target: the mean error of the chosen model, by the metric")
        self.metric = QComboBox()
        self.metric.addItems(METRICS)
        self.metric.setCurrentText(str(target.metric))
        self.metric.setToolTip(
            "mean: |dE| over the mesh's mean irradiance (shadows weigh little); vertex: "
            f"|dE| over each vertex's own irradiance, floored at {VERTEX_FLOOR:.0%} of the "
            "mean (shadows as seen)"
        )
        self.p99 = QDoubleSpinBox()
        self.p99.setRange(0.0, 500.0)
        self.p99.setDecimals(1)
        self.p99.setSuffix(" %")
        self.p99.setSpecialValueText("no p99")
        self.p99.setValue(0.0 if target.p99 is None else target.p99 * 100)
        self.p99.setToolTip(
            "a bound on the metric's 99th percentile (met when the top of its 95 % interval "
            f"is within it; {P99_SAMPLE} vertices judged); 'no p99': none"
        )
        for label, widget in (("within", self.tol), ("", self.metric), ("p99", self.p99)):
            if label:
                layout.addWidget(QLabel(label))
            layout.addWidget(widget)
        self.tol.valueChanged.connect(self._emit)
        self.metric.currentTextChanged.connect(self._emit)
        self.p99.valueChanged.connect(self._emit)

    def target(self) -> AutoTarget:
        """The target the controls show."""
        p99 = self.p99.value()
        return AutoTarget(
            self.tol.value() / 100, Metric(self.metric.currentText()), p99 / 100 if p99 else None
        )

    def _emit(self, *_args) -> None:
        self.changed.emit(self.target())
