"""Basis lobes panel: every Y_lm up to the current lmax (thesis figure 2), and the light.

The light's lobe (top right, labelled) is the luminance of the current, rotated
environment reconstructed at lmax. The camera is fitted to every lobe drawn, with a
margin, whenever the pyramid, the light or the panel's size changes.

Choosing a lobe in the list shows that coefficient alone in the main view (display mode
``coeff:<i>``); "all" goes back to the full shading.
"""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QComboBox
from pyvistaqt import QtInteractor

from shvis.app.panels.base import Panel
from shvis.lighting.bands import LUMINANCE
from shvis.render.lobes import add_lobe, basis_lobe, lobe_mesh
from shvis.sh import index

#: Bands drawn at most (the pyramid of lmax 6 already has 49 lobes).
MAX_DRAWN = 6
#: Room left around the lobes after fitting them (fraction of the view).
MARGIN = 0.12
ENV_LABEL = "light: rotated environment\n(luminance, at lmax)"


class LobesPanel(Panel):
    """A small 3-D view of the basis pyramid plus the environment's reconstruction."""

    title = "Basis lobes"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent)
        self.choice = QComboBox()
        self.layout().addWidget(self.choice)
        self.plotter = QtInteractor(self, auto_update=False)
        self.plotter.set_background("white")
        self.layout().addWidget(self.plotter.interactor)
        self.choice.currentIndexChanged.connect(self._chosen)
        self.listen("light", "environment")
        self.listen("display", slot=self._sync_choice)
        self.refresh()

    def _chosen(self, row: int) -> None:
        if row <= 0:
            if self.model.display.mode.startswith("coeff:"):
                self.model.set_display(mode="sh_ao")
            return
        self.model.set_display(mode=f"coeff:{row - 1}")

    def _sync_choice(self) -> None:
        mode = self.model.display.mode
        want = int(mode.split(":")[1]) + 1 if mode.startswith("coeff:") else 0
        if self.choice.currentIndex() != want and want < self.choice.count():
            self.choice.blockSignals(True)
            self.choice.setCurrentIndex(want)
            self.choice.blockSignals(False)

    def refresh(self) -> None:
        """Redraw from the model."""
        lmax = self.model.lmax
        self.choice.blockSignals(True)
        self.choice.clear()
        self.choice.addItem("all coefficients")
        for l in range(lmax + 1):
            for m in range(-l, l + 1):
                self.choice.addItem(f"Y[{l},{m}]  (i = {index(l, m)})")
        self.choice.blockSignals(False)
        self._sync_choice()
        p = self.plotter
        drawn = min(lmax, MAX_DRAWN)
        if getattr(self, "_drawn", None) != drawn:  # the pyramid depends on lmax only
            p.clear_actors()
            self._env_actor = None
            for l in range(drawn + 1):
                for m in range(-l, l + 1):
                    lobe = basis_lobe(l, m, resolution=24)
                    lobe.points *= 0.5 / max(np.abs(lobe.points).max(), 1e-12)
                    add_lobe(p, lobe, offset=(m * 1.1, 0.0, -l * 1.1))
            p.camera_position = [
                (0.0, -12.0 * (drawn + 1), 3.0 - drawn * 0.55),
                (-1.1, 0.0, -drawn * 0.55),
                (0.0, 0.0, 1.0),
            ]
            p.enable_parallel_projection()
            p.add_text(f"Y_lm, l = 0..{drawn}", position="upper_left", font_size=8, color="k")
            self._label = None
            self._drawn = drawn
        if getattr(self, "_env_actor", None) is not None:
            p.remove_actor(self._env_actor)
            self._env_actor = None
        if self.model.environment is not None:
            light = self.model.light() @ LUMINANCE
            env_lobe = lobe_mesh(light, resolution=32)
            env_lobe.points *= 1.2 / max(np.abs(env_lobe.points).max(), 1e-12)
            # top right: the pyramid's upper rows leave that corner free
            self._env_actor = add_lobe(p, env_lobe, offset=(max(drawn, 2) * 1.1, 0.0, -0.3))
            if getattr(self, "_label", None) is None:
                self._label = p.add_text(
                    ENV_LABEL, position="upper_right", font_size=8, color="darkgreen"
                )
        self._fit()
        p.render()

    def _fit(self) -> None:
        """Every lobe in view, with :data:`MARGIN` to spare."""
        self.plotter.reset_camera()
        self.plotter.camera.parallel_scale *= 1.0 + 2.0 * MARGIN

    def resizeEvent(self, event) -> None:
        """Refit the lobes to the new aspect ratio."""
        super().resizeEvent(event)
        if getattr(self, "_drawn", None) is not None:
            self._fit()
            self.plotter.render()

    def closeEvent(self, event) -> None:
        """Stop jobs, save the layout, release panels and plotters."""
        self.plotter.close()
        super().closeEvent(event)
