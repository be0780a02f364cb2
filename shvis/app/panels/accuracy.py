"""Accuracy panel: the error view's histogram, and error versus lmax, pure SH and hybrid.

For the selected mesh, against its ray-traced reference at the current orientation
(traced by *Trace reference* -- the window connects it -- or when the ``error`` view is
chosen): the histogram of the shown model's per-vertex relative error with its mean and
p99 -- the 3-D view's own model (lights, lamp, pose as shown) -- and the mean error of pure
SH and of the hybrid (the map's brightest lights taken out) at every lmax the bake holds.
"""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QLabel, QPushButton

from shvis.accuracy.curves import error_curves, error_stats
from shvis.accuracy.metric import Metric
from shvis.app.model import MAX_LIGHTS
from shvis.app.panels.base import PlotPanel
from shvis.bake.light_visibility import LightShadows
from shvis.lighting.lights import extract_lights


class AccuracyPanel(PlotPanel):
    """Error histogram and error-vs-lmax curves of the selected mesh."""

    title = "Accuracy"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent, figsize=(4.0, 3.4))
        self.summary = QLabel("")
        self.summary.setWordWrap(True)
        self.layout().addWidget(self.summary)
        self.trace_button = QPushButton("Trace reference")
        self.trace_button.setToolTip("Ray-trace every vertex's irradiance (no SH) to compare")
        self.layout().addWidget(self.trace_button)
        self._shadows: LightShadows | None = None
        self.stats: dict[str, tuple[float, float]] = {}  # what the panel shows, for tests
        self.listen("meshes", "selection", "light", "display", "environment", "lamp", "pose")
        self.refresh()

    def refresh(self) -> None:
        """Redraw from the model."""
        self.figure.clear()
        self.stats = {}
        index, entry = self.model.selected, self.model.selected_mesh()
        reference = self.model.reference(index) if entry is not None else None
        if reference is None:
            ax = self.figure.add_subplot(111)
            ax.axis("off")
            ax.text(
                0.5,
                0.5,
                "no reference for this mesh and orientation:\npress Trace reference",
                ha="center",
                va="center",
            )
            self.summary.setText("")
            self.canvas.draw_idle()
            return
        baked = entry.baked
        to_object = entry.rotation.T
        env = self.model.oriented_environment().rotated(to_object)
        split = extract_lights(env, MAX_LIGHTS)
        shadows = self._shadows_for(baked)
        visibility = shadows.visibility(split.lights)
        shown = self.model.lights()
        errors = self._shown_errors(index)
        mean, p99 = self.stats["shown"] = error_stats(errors)
        vertex_mean, vertex_p99 = self.stats["shown vertex"] = error_stats(
            self._shown_errors(index, Metric.VERTEX)
        )
        curves = error_curves(baked, env, reference, split, visibility)
        for curve in curves:
            self.stats[curve.label] = (min(curve.mean), curve.mean[-1])
        hist, lines = self.figure.subplots(1, 2)
        hist.hist(100 * errors, bins=40, color="tab:purple")
        hist.axvline(100 * mean, color="k", label=f"mean {mean:.2%}")
        hist.axvline(100 * p99, color="tab:red", ls="--", label=f"p99 {p99:.2%}")
        hist.set(xlabel="relative error (%)", ylabel="vertices", title="shown model")
        hist.legend(fontsize=7)
        for curve in curves:
            lines.semilogy(
                curve.lmaxes, 100 * np.maximum(curve.mean, 1e-6), "o-", label=curve.label
            )
        lines.set(xlabel="lmax", ylabel="mean error (%)", title="error vs lmax")
        lines.legend(fontsize=7)
        lights = len(shown)
        model = f"{lights} light(s) + SH" if lights else "pure SH"
        noise = float(reference.stderr.mean() / max(reference.irradiance.mean(), 1e-300))
        rings = self.model.ringing()
        self.stats["ringing"] = 0.0 if rings is None else rings.fraction
        self.stats["below noise"] = float(self._view_mesh(index).below_noise().mean())
        self.summary.setText(
            f"{entry.name}: {model} lmax {self.model.lmax}: mean {mean:.2%}, p99 {p99:.2%} "
            f"(per vertex: mean {vertex_mean:.2%}, p99 {vertex_p99:.2%}) "
            f"against a {reference.describe()} reference (noise {noise:.2%}, taken out); "
            f"{self.stats['below noise']:.1%} of vertices below the reference's noise; "
            f"irradiance negative on {self.stats['ringing']:.1%} of directions"
        )
        self.canvas.draw_idle()

    def _shown_errors(self, index: int, metric: Metric = Metric.MEAN) -> np.ndarray:
        """The error view's numbers: the 3-D view's own model of mesh ``index``, by ``metric``."""
        return self._view_mesh(index).errors(metric)  # it holds the model's reference already

    def _view_mesh(self, index: int):
        """The 3-D view's controller of mesh ``index``."""
        view = getattr(self.window(), "view", None)
        if view is None or index >= len(view.meshes):
            raise RuntimeError("the Accuracy panel lives in the workbench window")
        return view.meshes[index]

    def _shadows_for(self, baked) -> LightShadows:
        if self._shadows is None or self._shadows.mesh is not baked:
            if self._shadows is not None:
                self._shadows.close()
            self._shadows = LightShadows(baked)
        return self._shadows

    def closeEvent(self, event) -> None:
        """Release the Embree scene with the panel."""
        if self._shadows is not None:
            self._shadows.close()
        super().closeEvent(event)
