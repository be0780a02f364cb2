"""The workbench window: the PyVista view in the middle, panels docked around it.

Menus and the toolbar only call the model (or start bake jobs); the view and the panels
follow the model's events. A bad file opens a dialog and leaves the scene as it was;
bakes go to the cache folder, never next to the user's files.
"""

from __future__ import annotations

import sys
from pathlib import Path

from PyQt5.QtCore import QSettings, Qt, QTimer, pyqtSignal
from PyQt5.QtWidgets import (
    QAction,
    QActionGroup,
    QComboBox,
    QDockWidget,
    QDoubleSpinBox,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QSlider,
    QSpinBox,
    QWidget,
)
from pyvistaqt import QtInteractor

from shvis.app.bake_job import BakeJob
from shvis.app.dialogs import BakeProgressDialog, BakeSettingsDialog
from shvis.app.interaction import Interaction
from shvis.app.model import MeshEntry, SceneModel
from shvis.app.panels.ao import AOPanel
from shvis.app.panels.benchmarks import BenchmarksPanel
from shvis.app.panels.lobes import LobesPanel
from shvis.app.panels.samples import SamplesPanel
from shvis.app.panels.sparsity import SparsityPanel
from shvis.app.panels.spectrum import SpectrumPanel
from shvis.app.view import SceneView
from shvis.bake import load_mesh
from shvis.bake.mesh_io import MESH_SUFFIXES
from shvis.lighting import Environment
from shvis.lighting.hdr_io import HDR_SUFFIXES
from shvis.lighting.tonemap import OPERATORS
from shvis.render.scene import cache_dir

MODES = ["sh_ao", "sh", "ao", "cpu_reference", "band:0", "band:1", "band:2"]
MAX_RECENT = 8


class MainWindow(QMainWindow):
    """The shvis workbench."""

    bake_finished = pyqtSignal()

    def __init__(
        self,
        model: SceneModel | None = None,
        settings: QSettings | None = None,
        batch: bool = False,
    ) -> None:
        super().__init__()
        self.batch = batch  # screenshot runs: errors go to stderr, no modal dialogs
        self.errors: list[str] = []
        self.setWindowTitle("shvis -- spherical-harmonics lighting workbench")
        self.resize(1500, 950)
        self.setAcceptDrops(True)
        self.model = model or SceneModel()
        self.settings = settings or QSettings("shvis", "workbench")
        self.plotter = QtInteractor(self)
        self.setCentralWidget(self.plotter.interactor)
        self.view = SceneView(self.model, self.plotter)
        self.jobs: list[BakeJob] = []
        self.panels = {}
        self._build_panels()
        self._build_toolbar()
        self._build_menus()
        self._build_status()
        self.interaction = Interaction(self)
        for name in ("light", "display", "meshes"):
            getattr(self.model.events, name).connect(self._sync_controls)
        self._sync_controls()
        self._restore()

    # ------------------------------------------------------------------ layout
    def _build_panels(self) -> None:
        right, bottom = Qt.RightDockWidgetArea, Qt.BottomDockWidgetArea
        layout = [
            (LobesPanel, right),
            (SpectrumPanel, right),
            (BenchmarksPanel, right),
            (SparsityPanel, bottom),
            (AOPanel, bottom),
            (SamplesPanel, bottom),
        ]
        docks = {right: [], bottom: []}
        for cls, area in layout:
            panel = cls(self.model, self)
            dock = QDockWidget(cls.title, self)
            dock.setObjectName(cls.__name__)
            dock.setWidget(panel)
            self.addDockWidget(area, dock)
            docks[area].append(dock)
            self.panels[cls.title] = panel
        for dock in docks[right][1:]:
            self.tabifyDockWidget(docks[right][0], dock)
        docks[right][0].raise_()
        first, *others = docks[bottom]
        for dock in others:
            self.splitDockWidget(first, dock, Qt.Horizontal)
            first = dock

    def _build_toolbar(self) -> None:
        files = self.addToolBar("Files")
        files.setObjectName("FilesToolbar")
        self._action(files, "Open mesh", self.open_mesh_dialog)
        self._action(files, "Open environment", self.open_env_dialog)
        self._action(files, "Bake...", self.bake_dialog)
        files.addSeparator()
        group = QActionGroup(self)
        self.mode_actions = {}
        for mode, text in (
            ("camera", "Camera"),
            ("environment", "Rotate environment"),
            ("object", "Move object"),
        ):
            action = QAction(text, self, checkable=True)
            action.triggered.connect(lambda _=False, m=mode: self.interaction.set_mode(m))
            group.addAction(action)
            files.addAction(action)
            self.mode_actions[mode] = action
        self.mode_actions["camera"].setChecked(True)
        bar = self.addToolBar("Lighting")
        bar.setObjectName("LightingToolbar")
        self.lmax_box = QSpinBox()
        self.lmax_box.setRange(0, self.model.max_lmax)
        self.lmax_box.setValue(self.model.lmax)
        self.lmax_box.valueChanged.connect(self.model.set_lmax)
        self.exposure_box = QDoubleSpinBox()
        self.exposure_box.setRange(-20, 20)
        self.exposure_box.setSingleStep(0.5)
        self.exposure_box.setValue(self.model.display.exposure)
        self.exposure_box.setDecimals(2)
        self.exposure_box.valueChanged.connect(lambda v: self.model.set_display(exposure=v))
        self.gamma_box = QDoubleSpinBox()
        self.gamma_box.setRange(0.0, 4.0)
        self.gamma_box.setSingleStep(0.1)
        self.gamma_box.setSpecialValueText("sRGB")
        self.gamma_box.valueChanged.connect(
            lambda v: self.model.set_display(gamma=v if v > 0 else None)
        )
        self.operator_box = QComboBox()
        self.operator_box.addItems(OPERATORS)
        self.operator_box.setCurrentText(self.model.display.operator)
        self.operator_box.currentTextChanged.connect(lambda t: self.model.set_display(operator=t))
        self.mode_box = QComboBox()
        self.mode_box.setEditable(True)
        self.mode_box.addItems(MODES)
        self.mode_box.activated.connect(lambda _: self._set_mode(self.mode_box.currentText()))
        self.scale_box = QDoubleSpinBox()
        self.scale_box.setRange(0.0, 100.0)
        self.scale_box.setSingleStep(0.1)
        self.scale_box.setValue(1.0)
        self.scale_box.valueChanged.connect(lambda v: self.model.set_display(sh_scale=v))
        self.ao_box = QDoubleSpinBox()
        self.ao_box.setRange(-1.0, 8.0)
        self.ao_box.setSpecialValueText("auto")
        self.ao_box.setValue(-1.0)
        self.ao_box.valueChanged.connect(
            lambda v: self.model.set_display(ao_exponent=v if v >= 0 else None)
        )
        self.yaw = QSlider(Qt.Horizontal)
        self.yaw.setRange(-180, 180)
        self.pitch = QSlider(Qt.Horizontal)
        self.pitch.setRange(-90, 90)
        for s in (self.yaw, self.pitch):
            s.setFixedWidth(140)
            s.valueChanged.connect(
                lambda _: self.model.set_env_angles(self.yaw.value(), self.pitch.value(), 0.0)
            )
        for label, widget in (
            ("lmax", self.lmax_box),
            ("exposure EV", self.exposure_box),
            ("gamma", self.gamma_box),
            ("tonemap", self.operator_box),
            ("mode", self.mode_box),
            ("SH scale", self.scale_box),
            ("AO^k", self.ao_box),
            ("env yaw", self.yaw),
            ("pitch", self.pitch),
        ):
            bar.addWidget(QLabel(f" {label} "))
            bar.addWidget(widget)

    def _build_menus(self) -> None:
        file_menu = self.menuBar().addMenu("&File")
        self._action(file_menu, "Open &mesh...", self.open_mesh_dialog, "Ctrl+O")
        self._action(file_menu, "Open &environment...", self.open_env_dialog, "Ctrl+E")
        self.recent_menu = file_menu.addMenu("Recent files")
        self._action(file_menu, "Save window &screenshot...", self.screenshot_dialog)
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", self.close, "Ctrl+Q")
        bake_menu = self.menuBar().addMenu("&Bake")
        self._action(bake_menu, "&Bake selected mesh...", self.bake_dialog, "Ctrl+B")
        view_menu = self.menuBar().addMenu("&View")
        for dock in self.findChildren(QDockWidget):
            view_menu.addAction(dock.toggleViewAction())
        self._refresh_recent()

    def _action(self, menu, text, slot, shortcut=None) -> QAction:
        action = QAction(text, self)
        if shortcut:
            action.setShortcut(shortcut)
        action.triggered.connect(lambda _=False: slot())
        menu.addAction(action)
        return action

    def _build_status(self) -> None:
        self.status_label = QLabel()
        self.statusBar().addPermanentWidget(self.status_label)
        self.timer = QTimer(self)
        self.timer.timeout.connect(self.update_status)
        self.timer.start(500)

    # ------------------------------------------------------------------ state -> widgets
    def set_env_angles(self, yaw: float, pitch: float, roll: float = 0.0) -> None:
        """Turn the environment and keep the sliders in step (mouse trackball mode)."""
        for slider, value in ((self.yaw, yaw), (self.pitch, pitch)):
            slider.blockSignals(True)
            slider.setValue(int(round(value)))
            slider.blockSignals(False)
        self.model.set_env_angles(yaw, pitch, roll)

    def _set_mode(self, mode: str) -> None:
        try:
            self.model.set_display(mode=mode)
        except ValueError as exc:
            self.show_error("Display mode", str(exc))

    def _sync_controls(self) -> None:
        for widget, value in ((self.lmax_box, self.model.lmax),):
            widget.blockSignals(True)
            widget.setRange(0, self.model.max_lmax)
            widget.setValue(value)
            widget.blockSignals(False)
        self.mode_box.blockSignals(True)
        self.mode_box.setCurrentText(self.model.display.mode)
        self.mode_box.blockSignals(False)
        yaw, pitch, _ = self.model.env_angles
        for slider, value in ((self.yaw, yaw), (self.pitch, pitch)):
            slider.blockSignals(True)
            slider.setValue(int(round(value)))
            slider.blockSignals(False)

    def update_status(self) -> None:
        """Frame time, vertices, coefficients and the current error estimate."""
        verts = sum(m.baked.n_points for m in self.model.meshes)
        n = (self.model.lmax + 1) ** 2
        text = (
            f"frame {self.view.frame_seconds() * 1e3:.1f} ms | {verts:,} vertices | "
            f"lmax {self.model.lmax}: {n} coefficients"
        )
        choice = self.model.band_choice() if self.model.environment is not None else None
        if choice is not None and self.model.lmax in choice.errors:
            mean, worst = choice.errors[self.model.lmax]
            text += f" | irradiance error mean {mean:.2%}, max {worst:.2%}"
        self.status_label.setText(text)

    # ------------------------------------------------------------------ files
    def show_error(self, title: str, message: str) -> None:
        """A modal error dialog (stderr in batch runs); the scene is left as it was."""
        self.errors.append(f"{title}: {message}")
        if self.batch:
            print(f"shvis: {title}: {message}", file=sys.stderr)
            return
        QMessageBox.critical(self, title, message)

    def open_mesh_dialog(self) -> None:
        """Ask for a mesh file and open it."""
        path, _ = QFileDialog.getOpenFileName(
            self, "Open mesh", "", f"Meshes ({' '.join('*' + s for s in MESH_SUFFIXES)})"
        )
        if path:
            self.open_mesh(path)

    def open_env_dialog(self) -> None:
        """Ask for an environment file and open it."""
        path, _ = QFileDialog.getOpenFileName(
            self, "Open environment", "", f"HDR images ({' '.join('*' + s for s in HDR_SUFFIXES)})"
        )
        if path:
            self.open_environment(path)

    def open_environment(self, path: str) -> bool:
        """Load an EXR/.hdr; on failure show the error and keep the current environment."""
        try:
            env = Environment.load(path)
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open environment", str(exc))
            return False
        self.model.set_environment(env)
        self._remember(path)
        return True

    def open_mesh(self, path: str, settings: dict | None = None) -> BakeJob | None:
        """Load a mesh and bake it off the GUI thread; it joins the scene when done."""
        try:
            mesh = load_mesh(path)
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open mesh", str(exc))
            return None
        self._remember(path)
        return self.start_bake(mesh, Path(path).stem, settings, source=path)

    def start_bake(
        self, mesh, name: str, settings: dict | None = None, source=None, replace: int | None = None
    ) -> BakeJob:
        """Bake ``mesh`` in a :class:`BakeJob` with a progress dialog."""
        settings = settings or {"lmax": self.model.lmax, "mode": "shadowed", "rays": 128}
        from shvis.bake.transfer import mesh_hash

        key = mesh_hash(mesh)[:16]
        path = (
            cache_dir() / f"{name}-{key}-l{settings['lmax']}-{settings['mode']}-"
            f"{settings['rays']}.vtp"
        )
        job = BakeJob(mesh, path, settings, self)
        dialog = BakeProgressDialog(job, name, self)

        def done(baked) -> None:
            entry = MeshEntry(name, baked, source)
            if replace is None:
                self.model.add_mesh(entry)
            else:
                self.model.replace_mesh(replace, entry)
            self.bake_finished.emit()

        job.succeeded.connect(done)
        job.failed.connect(lambda msg: self.show_error("Bake failed", msg))
        job.failed.connect(lambda _: self.bake_finished.emit())
        job.cancelled.connect(self.bake_finished.emit)
        job.finished.connect(lambda: self.jobs.remove(job) if job in self.jobs else None)
        self.jobs.append(job)
        self._progress = dialog
        dialog.show()
        job.start()
        return job

    def bake_dialog(self) -> BakeJob | None:
        """Re-bake the selected mesh with chosen settings; Cancel keeps the old result."""
        entry = self.model.selected_mesh()
        if entry is None:
            self.show_error("Bake", "no mesh selected: open one first")
            return None
        dialog = BakeSettingsDialog(lmax=self.model.lmax, parent=self)
        if dialog.exec_() != BakeSettingsDialog.Accepted:
            return None
        return self.start_bake(
            entry.baked, entry.name, dialog.settings(), entry.source, replace=self.model.selected
        )

    def screenshot_dialog(self) -> None:
        """Ask for a PNG path and save the window there."""
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "shvis.png", "PNG (*.png)")
        if path:
            self.save_screenshot(path)

    def flush_panels(self) -> None:
        """Bring every panel up to date now (pending redraws are otherwise delayed)."""
        for panel in self.panels.values():
            panel.flush()

    def save_screenshot(self, path: str | Path) -> Path:
        """The whole window (plotter and panels) as a PNG."""
        from shvis.io_utils import atomic_path

        self.flush_panels()
        self.plotter.render()
        path = Path(path)
        with atomic_path(path) as tmp:
            if not self.grab().save(str(tmp), "PNG"):
                raise OSError(f"{path}: could not write the screenshot")
        return path

    # ------------------------------------------------------------------ drag and drop
    def dragEnterEvent(self, event) -> None:
        """Accept dragged files."""
        if event.mimeData().hasUrls():
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        """Open dropped meshes and environments."""
        for url in event.mimeData().urls():
            self.open_path(url.toLocalFile())

    def open_path(self, path: str) -> None:
        """Open a mesh or an environment by its extension."""
        if Path(path).suffix.lower() in HDR_SUFFIXES:
            self.open_environment(path)
        else:
            self.open_mesh(path)

    # ------------------------------------------------------------------ settings
    def _remember(self, path: str) -> None:
        recent = [p for p in self.settings.value("recent", [], type=list) if p != path]
        self.settings.setValue("recent", [path, *recent][:MAX_RECENT])
        self._refresh_recent()

    def _refresh_recent(self) -> None:
        self.recent_menu.clear()
        for path in self.settings.value("recent", [], type=list):
            action = self.recent_menu.addAction(path)
            action.triggered.connect(lambda _=False, p=path: self.open_path(p))

    def _restore(self) -> None:
        state = self.settings.value("window_state")
        if state is not None:
            self.restoreState(state)

    def closeEvent(self, event) -> None:
        """Stop jobs, save the layout, release panels and plotters."""
        self.settings.setValue("window_state", self.saveState())
        for job in list(self.jobs):
            job.cancel()
            job.wait()
        self.timer.stop()
        for dock in self.findChildren(QDockWidget):
            widget: QWidget = dock.widget()
            widget.close()
        self.view.disconnect()
        self.plotter.close()
        super().closeEvent(event)
