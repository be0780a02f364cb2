"""The mesh list dock: every mesh in the scene, to select, show or hide, re-bake, remove.

One row per :class:`~shvis.app.model.MeshEntry` (checkbox: visible). Below the list, the
selected mesh's bake settings (band limit, mode, rays and scheme, vertices) and what
loading and baking said about its file; for a keyframed mesh a *pose* slider (degrees);
a *mirror F0* box giving the whole mesh a Fresnel mirror layer.
Changes go through the model; the widget follows the model's ``meshes``, ``selection``,
``visibility`` and ``pose`` events.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from PyQt5.QtCore import Qt
from PyQt5.QtWidgets import (
    QDoubleSpinBox,
    QHBoxLayout,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QPushButton,
    QSlider,
    QVBoxLayout,
    QWidget,
)

from shvis.app.model import MeshEntry, SceneModel
from shvis.bake.settings import part_ids_of, settings_of
from shvis.lighting.reflection import Material


def describe(entry: MeshEntry) -> str:
    """The bake and the file's warnings, as the dock shows them (plain text)."""
    settings = settings_of(entry.baked)
    lines = [f"{entry.name}: {entry.baked.n_points:,} vertices, {entry.baked.n_cells:,} triangles"]
    if settings is not None:
        rays = f", {settings.rays} {settings.scheme} rays" if settings.traced else ""
        lines.append(f"bake: lmax {settings.lmax}, {settings.mode}{rays}")
    if entry.source:
        lines.append(f"from {entry.source}")
    lines.extend(f"warning: {w}" for w in entry.warnings)
    return "\n".join(lines)


class MeshListPanel(QWidget):
    """List of meshes with visibility checkboxes and Frame / Re-bake / Remove buttons."""

    title = "Meshes"

    def __init__(
        self,
        model: SceneModel,
        frame: Callable[[], None],
        rebake: Callable[[], None],
        parent=None,
    ) -> None:
        super().__init__(parent)
        self.model = model
        self.list = QListWidget()
        self.info = QLabel()
        self.info.setWordWrap(True)
        self.info.setTextInteractionFlags(Qt.TextSelectableByMouse)
        buttons = QHBoxLayout()
        self.buttons = {}
        for text, slot in (
            ("Frame", frame),
            ("Re-bake...", rebake),
            ("Remove", self.remove_selected),
        ):
            button = QPushButton(text)
            button.clicked.connect(lambda _=False, s=slot: s())
            buttons.addWidget(button)
            self.buttons[text] = button
        self.pose_label = QLabel("pose")
        self.pose = QSlider(Qt.Horizontal)
        self.pose.setToolTip("The moving part's angle: the shader blends the two keyframes")
        self.pose.valueChanged.connect(self._pose_moved)
        pose_row = QHBoxLayout()
        pose_row.addWidget(self.pose_label)
        pose_row.addWidget(self.pose, 1)
        self.mirror = QDoubleSpinBox()
        self.mirror.setRange(-0.01, 1.0)
        self.mirror.setSingleStep(0.05)
        self.mirror.setSpecialValueText("diffuse")
        self.mirror.setToolTip(
            "Mirror layer of the whole mesh: Fresnel F0 (0.04 clear coat, 0.9 chrome)"
        )
        self.mirror.valueChanged.connect(self._mirror_changed)
        pose_row.addWidget(QLabel("mirror F0"))
        pose_row.addWidget(self.mirror)
        layout = QVBoxLayout(self)
        layout.addWidget(self.list, 1)
        layout.addLayout(buttons)
        layout.addLayout(pose_row)
        layout.addWidget(self.info)
        self.list.currentRowChanged.connect(self._row_chosen)
        self.list.itemChanged.connect(self._item_changed)
        self._slots = {
            "meshes": self.refresh,
            "selection": self.refresh,
            "visibility": self.refresh,
            "pose": self._sync_pose,
        }
        for name, slot in self._slots.items():
            getattr(model.events, name).connect(slot)
        self.refresh()

    def refresh(self) -> None:
        """Rows, checkboxes, the current row and the info text from the model."""
        self.list.blockSignals(True)
        try:
            self.list.clear()
            for entry in self.model.meshes:
                item = QListWidgetItem(entry.name + (" (!)" if entry.warnings else ""))
                item.setFlags(item.flags() | Qt.ItemIsUserCheckable)
                item.setCheckState(Qt.Checked if entry.visible else Qt.Unchecked)
                item.setToolTip(describe(entry))
                self.list.addItem(item)
            if self.model.selected is not None:
                self.list.setCurrentRow(self.model.selected)
        finally:
            self.list.blockSignals(False)
        entry = self.model.selected_mesh()
        self.info.setText(describe(entry) if entry is not None else "no mesh: open one")
        for button in self.buttons.values():
            button.setEnabled(entry is not None)
        self._sync_pose()

    def _sync_pose(self) -> None:
        """The pose slider: the selected mesh's keyframe range and angle (else disabled)."""
        entry = self.model.selected_mesh()
        keyed = entry is not None and entry.keyframes is not None
        self.pose.blockSignals(True)
        try:
            if keyed:
                angles = entry.keyframes.angles
                self.pose.setRange(int(np.floor(angles.min())), int(np.ceil(angles.max())))
                self.pose.setValue(int(round(entry.pose)))
                self.pose_label.setText(f"pose {entry.pose:.0f}°")
        finally:
            self.pose.blockSignals(False)
        self.pose.setEnabled(keyed)
        self.pose_label.setEnabled(keyed)
        self.mirror.blockSignals(True)
        if entry is not None and entry.materials:
            self.mirror.setValue(next(iter(entry.materials.values())).f0)
        else:
            self.mirror.setValue(-0.01)
        self.mirror.blockSignals(False)
        self.mirror.setEnabled(entry is not None)
        if not keyed:
            self.pose_label.setText("pose")

    def _mirror_changed(self, value: float) -> None:
        index = self.model.selected
        if index is None:
            return
        entry = self.model.meshes[index]
        parts = np.unique(part_ids_of(entry.baked))
        materials = {} if value < 0 else {int(p): Material(value) for p in parts}
        self.model.set_materials(index, materials)

    def _pose_moved(self, value: int) -> None:
        if self.model.selected is not None:
            self.model.set_pose(self.model.selected, float(value))

    def _row_chosen(self, row: int) -> None:
        if 0 <= row < len(self.model.meshes) and row != self.model.selected:
            self.model.set_selected(row)

    def _item_changed(self, item: QListWidgetItem) -> None:
        row = self.list.row(item)
        if 0 <= row < len(self.model.meshes):
            self.model.set_visible(row, item.checkState() == Qt.Checked)

    def remove_selected(self) -> None:
        """Take the selected mesh out of the scene."""
        if self.model.selected is not None:
            self.model.remove_mesh(self.model.selected)

    def closeEvent(self, event) -> None:
        """Stop observing the model."""
        for name, slot in self._slots.items():
            getattr(self.model.events, name).disconnect(slot)
        super().closeEvent(event)
