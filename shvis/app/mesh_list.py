"""The mesh list dock: every mesh in the scene, to select, show or hide, re-bake, remove.

One row per :class:`~shvis.app.model.MeshEntry` (checkbox: visible). Below the list, the
selected mesh's bake settings (band limit, mode, rays and scheme, vertices) and what
loading and baking said about its file; for a keyframed mesh a *pose* slider (degrees);
a materials row: which part (all, or one ``part_id``), its Fresnel mirror *F0* and its
*glass* transmission (:class:`~shvis.lighting.reflection.Material`).
Changes go through the model; the widget follows the model's ``meshes``, ``selection``,
``visibility`` and ``pose`` events.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from PyQt5.QtCore import Qt, pyqtSignal
from PyQt5.QtWidgets import (
    QComboBox,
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
from shvis.app.spin_boxes import RangeDoubleSpinBox
from shvis.bake.baked import BakedMesh
from shvis.lighting.reflection import Material


def describe(entry: MeshEntry) -> str:
    """The bake and the file's warnings, as the dock shows them (plain text)."""
    settings = BakedMesh.from_polydata(entry.baked).settings
    lines = [f"{entry.name}: {entry.baked.n_points:,} vertices, {entry.baked.n_cells:,} triangles"]
    if settings is not None:
        rays = f", {settings.rays} {settings.scheme} rays" if settings.traced else ""
        lines.append(f"bake: lmax {settings.lmax}, {settings.mode}{rays}")
    if entry.source:
        lines.append(f"from {entry.source}")
    lines.extend(f"warning: {w}" for w in entry.warnings)
    return "\n".join(lines)


def _parts(entry: MeshEntry) -> list[int]:
    """The mesh's part ids (``part_id``), each once, in order."""
    return [int(p) for p in np.unique(BakedMesh.from_polydata(entry.baked).part_ids)]


class MeshListPanel(QWidget):
    """List of meshes with visibility checkboxes and Frame / Re-bake / Remove buttons."""

    title = "Meshes"
    #: A typed value refused: a title and the message saying the allowed range.
    refused = pyqtSignal(str, str)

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
        for text, slot, tip in (
            ("Frame", frame, "The selected mesh fills the view (Ctrl+F)"),
            ("Re-bake...", rebake, "Bake the selected mesh again with chosen settings (Ctrl+B)"),
            ("Remove", self.remove_selected, "Take the selected mesh out of the scene"),
        ):
            button = QPushButton(text)
            button.setToolTip(tip)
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
        self.mirror = RangeDoubleSpinBox("F0", -0.01, 1.0, -0.01, 0.05)
        self.mirror.setSpecialValueText("diffuse")
        self.mirror.setToolTip(
            "Mirror layer of the whole mesh: Fresnel F0 (0.04 clear coat, 0.9 chrome)"
        )
        self.mirror.valueChanged.connect(self._material_changed)
        self.glass = RangeDoubleSpinBox("glass", 0.0, 1.0, 0.0, 0.1)
        self.glass.setToolTip(
            "Glass: the share of unreflected light that passes through (0 opaque, 0.9 a "
            "window); needs a mirror F0"
        )
        self.glass.valueChanged.connect(self._material_changed)
        for box in (self.mirror, self.glass):
            box.refused.connect(lambda message: self.refused.emit("Material", message))
        self.part = QComboBox()
        self.part.setToolTip("The part (part_id) the mirror and glass boxes set")
        self.part.activated.connect(lambda _=0: self._sync_materials())
        self.part.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.part.setMinimumContentsLength(6)
        material_row = QHBoxLayout()
        material_row.addWidget(self.part)
        for label, box in (("F0", self.mirror), ("glass", self.glass)):
            material_row.addWidget(QLabel(label))
            material_row.addWidget(box)
        layout = QVBoxLayout(self)
        layout.addWidget(self.list, 1)
        layout.addLayout(buttons)
        layout.addLayout(pose_row)
        layout.addLayout(material_row)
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
        if entry is not None:
            self.info.setText(describe(entry))
        elif self.model.meshes:
            self.info.setText("no mesh selected: select one in the list")
        else:
            self.info.setText("no mesh: open one")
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
        if not keyed:
            self.pose_label.setText("pose")
        self._sync_parts()

    def _sync_parts(self) -> None:
        """The part chooser: all parts, then each ``part_id`` of the selected mesh."""
        entry = self.model.selected_mesh()
        parts = [] if entry is None else _parts(entry)
        wanted = ["all parts"] + [f"part {p}" for p in parts] if len(parts) > 1 else ["all parts"]
        if [self.part.itemText(i) for i in range(self.part.count())] != wanted:
            self.part.clear()
            self.part.addItems(wanted)
        self.part.setEnabled(len(wanted) > 1)
        self._sync_materials()

    def _chosen_parts(self, entry: MeshEntry) -> list[int]:
        text = self.part.currentText()
        return [int(text.split()[1])] if text.startswith("part ") else _parts(entry)

    def _sync_materials(self) -> None:
        """The mirror and glass boxes show the chosen part's material (the first's)."""
        entry = self.model.selected_mesh()
        material = None
        if entry is not None:
            material = next(
                (entry.materials[p] for p in self._chosen_parts(entry) if p in entry.materials),
                None,
            )
        for box, value in (
            (self.mirror, -0.01 if material is None else material.f0),
            (self.glass, 0.0 if material is None else material.transmission),
        ):
            box.blockSignals(True)
            box.setValue(value)
            box.blockSignals(False)
            box.setEnabled(entry is not None)

    def _material_changed(self, _value: float = 0.0) -> None:
        index = self.model.selected
        if index is None:
            return
        entry = self.model.meshes[index]
        materials = dict(entry.materials)
        f0, glass = self.mirror.value(), self.glass.value()
        for part in self._chosen_parts(entry):
            if f0 < 0:
                materials.pop(part, None)
            else:
                materials[part] = Material(f0, transmission=glass)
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
