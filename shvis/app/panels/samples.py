"""Sample distribution panel: a scheme's directions on the sphere and in (phi, cos theta)."""

from __future__ import annotations

import numpy as np
from PyQt5.QtWidgets import QComboBox, QHBoxLayout, QLabel, QWidget

from shvis.app.panels.base import PlotPanel
from shvis.app.spin_boxes import RangeSpinBox
from shvis.sh.sampling import SPHERE_SCHEMES, sample_sphere


def uniformity_chi2(dirs: np.ndarray, cells: int = 8) -> float:
    """Chi-square per degree of freedom of counts in a cells x cells grid of (phi, cos t).

    Equal-area cells, so a uniform distribution gives about 1 (i.i.d. random) and a
    stratified one much less.
    """
    phi = np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi) / (2 * np.pi)
    z = (dirs[:, 2] + 1) / 2
    counts, _, _ = np.histogram2d(phi, z, bins=cells, range=[[0, 1], [0, 1]])
    expected = len(dirs) / cells**2
    return float(((counts - expected) ** 2 / expected).sum() / (cells**2 - 1))


class SamplesPanel(PlotPanel):
    """Pick a scheme and count; see the points and a uniformity statistic.

    A newly selected (or re-baked) mesh sets the scheme and count to its bake's own, so
    the panel first shows what the bake traced; the user may then pick others.
    """

    title = "Sample distribution"

    def __init__(self, model, parent=None) -> None:
        super().__init__(model, parent, figsize=(4.5, 2.6))
        row = QWidget()
        row.setLayout(QHBoxLayout())
        self.scheme = QComboBox()
        self.scheme.addItems([s for s in SPHERE_SCHEMES])
        self.scheme.setCurrentText("stratified")
        self.count = RangeSpinBox("sample count", 16, 16384, 256)
        self.count.refused.connect(lambda message: self.failed.emit(f"{self.title}: {message}"))
        self.stat = QLabel()  # its own line: the row fits a narrow column (small screens)
        for w in (self.scheme, self.count):
            row.layout().addWidget(w)
        self.layout().addWidget(row)
        self.layout().addWidget(self.stat)
        self.bake_label = QLabel()  # what the selected mesh's bake really traced
        self.bake_label.setWordWrap(True)  # a narrow column on a small screen
        self.layout().addWidget(self.bake_label)
        self._followed: int | None = None  # the bake whose scheme and count are shown
        self.scheme.currentTextChanged.connect(lambda _: self.refresh())
        self.count.valueChanged.connect(lambda _: self.refresh())
        self.listen("selection", "meshes")
        self.refresh()

    def picked_rays(self):
        """``(dirs, blocked, bent)`` of the picked vertex, or None."""
        entry = self.model.selected_mesh()
        if entry is None or self.model.picked_vertex is None:
            return None
        from shvis.bake.ray_plan import vertex_rays

        try:
            return vertex_rays(entry.baked, self.model.picked_vertex)
        except ValueError:  # unshadowed bakes cast no rays
            return None

    def bake_text(self) -> str:
        """The selected mesh's ray settings, as baked."""
        from shvis.bake.baked import BakedMesh

        entry = self.model.selected_mesh()
        settings = BakedMesh.from_polydata(entry.baked).settings if entry is not None else None
        if settings is None:
            return "no mesh selected" if entry is None else f"{entry.name}: no bake settings"
        if not settings.traced:
            return f"{entry.name}: {settings.mode}, no rays (closed form)"
        return (
            f"{entry.name}: {settings.rays} {settings.scheme} rays per vertex "
            f"({settings.mode}, lmax {settings.lmax}, seed {settings.seed})"
        )

    def follow_bake(self) -> None:
        """Show the selected mesh's own scheme and count, once per bake (then the user's)."""
        from shvis.bake.baked import BakedMesh

        entry = self.model.selected_mesh()
        settings = BakedMesh.from_polydata(entry.baked).settings if entry is not None else None
        if settings is None or not settings.traced or settings.scheme not in SPHERE_SCHEMES:
            return
        bake_id = id(entry.baked)
        if bake_id == self._followed:
            return
        self._followed = bake_id
        for widget in (self.scheme, self.count):
            widget.blockSignals(True)
        try:
            self.scheme.setCurrentText(settings.scheme)
            self.count.setValue(min(max(settings.rays, self.count.minimum()), self.count.maximum()))
        finally:
            for widget in (self.scheme, self.count):
                widget.blockSignals(False)

    def refresh(self) -> None:
        """Redraw from the model (the scheme and count following a newly selected bake)."""
        self.follow_bake()
        self.bake_label.setText(self.bake_text())
        dirs, _ = sample_sphere(self.scheme.currentText(), self.count.value(), seed=0)
        self.figure.clear()
        ax3 = self.figure.add_subplot(121, projection="3d")
        rays = self.picked_rays()
        if rays is None:
            ax3.scatter(*dirs.T, s=2, c=dirs[:, 2], cmap="viridis")
            ax3.set_title("scheme on the sphere", fontsize=8)
        else:
            ray_dirs, blocked, bent = rays
            ax3.scatter(*ray_dirs[~blocked].T, s=3, c="tab:green")
            ax3.scatter(*ray_dirs[blocked].T, s=3, c="tab:red")
            ax3.quiver(0, 0, 0, *bent, color="orange", linewidth=2)
            ax3.set_title(
                f"vertex {self.model.picked_vertex}: {int((~blocked).sum())} free "
                f"(green), {int(blocked.sum())} hit (red), bent normal",
                fontsize=8,
            )
        ax3.set_box_aspect((1, 1, 1))
        ax3.set_axis_off()
        ax = self.figure.add_subplot(122)
        phi = np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi)
        ax.scatter(phi, dirs[:, 2], s=2)
        ax.set(xlabel="phi (rad)", ylabel="cos theta", xlim=(0, 2 * np.pi), ylim=(-1, 1))
        self.stat.setText(f"N={len(dirs)}  chi2/dof={uniformity_chi2(dirs):.2f}")
        self.canvas.draw_idle()
