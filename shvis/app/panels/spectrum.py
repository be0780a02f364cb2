"""Band spectrum panel: energy per band of the light (thesis figure 3) and the band count."""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QLabel

from shvis.app.panels.base import PlotPanel
from shvis.lighting.bands import LmaxChoice, band_spectrum


def spectrum_text(choice: LmaxChoice, lmax: int, errors: tuple[float, float]) -> str:
    """The panel's caption: the recommendation, said as it is when the goal was missed."""
    goal = f"irradiance within {choice.tol:.0%}"
    if choice.reached:
        head = f"recommended lmax {choice.lmax} for {goal}"
    else:
        head = f"{goal} not reached up to lmax {choice.lmax}; best there"
    return (
        f"{head} (mean {choice.mean_error:.2%}, max {choice.max_error:.2%}); "
        f"at lmax {lmax}: mean {errors[0]:.2%}, max {errors[1]:.2%}"
    )


class SpectrumPanel(PlotPanel):
    """Energy per SH band of the current light, with the recommended lmax and its error."""

    title = "Band spectrum"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent)
        self.label = QLabel()
        self.label.setWordWrap(True)
        self.layout().addWidget(self.label)
        self.listen("environment", "light")
        self.refresh()

    def refresh(self) -> None:
        """Redraw from the model."""
        self.figure.clear()
        ax = self.figure.add_subplot(111)
        if self.model.environment is None:
            ax.text(0.5, 0.5, "no environment", ha="center")
            self.canvas.draw_idle()
            return
        # band energies do not change under rotation: one projection per environment
        if getattr(self, "_spectrum_of", None) is not self.model.environment:
            self._spectrum = band_spectrum(self.model.environment.project(8))
            self._spectrum_of = self.model.environment
        spec = self._spectrum
        bands = np.arange(len(spec.per_band))
        colors = ["tab:blue" if b <= self.model.lmax else "lightgrey" for b in bands]
        ax.bar(bands, np.maximum(spec.per_band, 1e-12), color=colors)
        ax.set_yscale("log")
        ax.set(
            xlabel="band l",
            ylabel="energy (map units$^2$ sr)",
            title="energy per band (blue: shown)",
        )
        choice = self.model.band_choice()
        errors = choice.errors.get(min(self.model.lmax, max(choice.errors)), (np.nan, np.nan))
        self.label.setText(spectrum_text(choice, self.model.lmax, errors))
        self.canvas.draw_idle()
