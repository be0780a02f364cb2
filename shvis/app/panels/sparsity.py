"""Rotation sparsity panel: |R_SH| of the current environment rotation, band blocks outlined."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle
from PyQt5.QtWidgets import QLabel

from shvis.app.panels.base import PlotPanel
from shvis.sh import rotation_matrix


class SparsityPanel(PlotPanel):
    """The dense SH rotation matrix as an image; only the band blocks are non-zero.

    It shows ``R_obj^T R_env``, the rotation the selected object's light goes through, so
    it changes while the environment or the selected object turns.
    """

    title = "Rotation sparsity"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent)
        self.label = QLabel()
        self.label.setWordWrap(True)  # a narrow column on a small screen
        self.layout().addWidget(self.label)
        self.listen("light", "selection")
        self.refresh()

    def refresh(self) -> None:
        """Redraw from the model."""
        lmax = self.model.lmax
        # the rotation the selected object's light goes through: R_obj^T R_env
        dense = np.abs(rotation_matrix(self.model.light_rotation(), lmax))
        n = dense.shape[0]
        self.figure.clear()
        ax = self.figure.add_subplot(111)
        ax.imshow(np.log10(dense + 1e-6), cmap="magma", vmin=-6, vmax=0)
        for l in range(lmax + 1):
            ax.add_patch(
                Rectangle(
                    (l * l - 0.5, l * l - 0.5), 2 * l + 1, 2 * l + 1, fill=False, ec="cyan", lw=0.8
                )
            )
        ax.set(title=f"log10 |R_SH|, lmax {lmax}", xticks=[], yticks=[])
        nonzero = int((dense > 1e-12).sum())
        blocks = sum((2 * l + 1) ** 2 for l in range(lmax + 1))
        self.label.setText(
            f"non-zero {nonzero} of {n * n} dense ({nonzero / (n * n):.1%}); "
            f"band blocks hold {blocks}"
        )
        self.canvas.draw_idle()
