"""AO panel: histogram of ambient occlusion over the selected mesh, AO-only and bent normals."""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QCheckBox, QHBoxLayout, QWidget

from shvis.app.panels.base import PlotPanel
from shvis.bake.baked import BakedMesh


class AOPanel(PlotPanel):
    """Histogram of the selected mesh's AO; toggles for the AO-only view and bent normals."""

    title = "AO field"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent)
        row = QWidget()
        row.setLayout(QHBoxLayout())
        self.ao_only = QCheckBox("AO only")
        self.bent = QCheckBox("bent normals")
        self.ao_only.setToolTip("Show the AO itself (display mode ao): 1 unoccluded, 0 shut in")
        self.bent.setToolTip("Draw the selected mesh's bent normals as glyphs")
        row.layout().addWidget(self.ao_only)
        row.layout().addWidget(self.bent)
        self.layout().addWidget(row)
        self.ao_only.toggled.connect(self._toggle_ao)
        self.bent.toggled.connect(lambda on: self.model.set_display(bent_normals=on))
        self.listen("meshes", "selection")
        self.listen("display", slot=self._sync_checks)  # the histogram does not change
        self.refresh()

    def _sync_checks(self) -> None:
        for box, on in (
            (self.ao_only, self.model.display.mode == "ao"),
            (self.bent, self.model.display.bent_normals),
        ):
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)

    def _toggle_ao(self, on: bool) -> None:
        if on != (self.model.display.mode == "ao"):
            self.model.set_display(mode="ao" if on else "sh_ao")

    def refresh(self) -> None:
        """Redraw from the model."""
        self._sync_checks()
        self.figure.clear()
        ax = self.figure.add_subplot(111)
        entry = self.model.selected_mesh()
        if entry is None:
            ax.text(0.5, 0.5, "no mesh", ha="center")
        else:
            baked = BakedMesh.from_polydata(entry.baked)
            ao = np.asarray(baked.ao, float)
            ax.hist(ao, bins=40, range=(0, 1), color="tab:green")
            ax.set(
                xlabel="AO (0-1, no unit)",
                ylabel="vertices",
                title=f"{entry.name}: mean {ao.mean():.3f} ({baked.mode})",
            )
        self.canvas.draw_idle()
