"""The workbench window: the PyVista view in the middle, panels docked around it.

Menus and the toolbar only call the model (or start bake jobs); the view and the panels
follow the model's events. A bad file opens a dialog and leaves the scene as it was;
bakes go to the cache folder, never next to the user's files.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import replace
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

from shvis.accuracy.reference import reference_irradiance
from shvis.app.bake_job import BakeJob
from shvis.app.dialogs import BakeProgressDialog, BakeSettingsDialog
from shvis.app.interaction import Interaction
from shvis.app.lamp_panel import LampPanel
from shvis.app.log_panel import LogPanel
from shvis.app.mesh_list import MeshListPanel
from shvis.app.model import MAX_LIGHTS, MeshEntry, SceneModel
from shvis.app.panels.accuracy import AccuracyPanel
from shvis.app.panels.ao import AOPanel
from shvis.app.panels.benchmarks import BenchmarksPanel
from shvis.app.panels.lobes import LobesPanel
from shvis.app.panels.samples import SamplesPanel
from shvis.app.panels.sparsity import SparsityPanel
from shvis.app.panels.spectrum import SpectrumPanel
from shvis.app.task_job import TaskJob
from shvis.app.view import SceneView
from shvis.bake import BakeCancelled
from shvis.bake.settings import BakeSettings
from shvis.lighting import Environment
from shvis.lighting.hdr_io import HDR_SUFFIXES
from shvis.lighting.tonemap import OPERATORS, SRGB, CameraResponse
from shvis.mesh import load_mesh
from shvis.mesh.io import MESH_SUFFIXES
from shvis.mesh.orient import ORIENT_MODES, UP_AXES
from shvis.shading.display import AUTO, PLAIN_MODES

MAX_RECENT = 8
#: What the workbench bakes a mesh with unless told otherwise: 256 spherical-Fibonacci
#: rays (at 128, sunny maps show speckle; Fibonacci has 0.55-0.6x stratified's noise).
GUI_BAKE = BakeSettings(rays=256, scheme="fibonacci")
#: Size the window asks for; it takes 90 % of the screen's free area when that is less.
PREFERRED_SIZE = (1500, 950)
#: Narrower than this (a 1280 x 720 screen), the bottom panels share one tabbed dock.
COMPACT_WIDTH = 1400
#: Gamma box value standing for sRGB, AO^k box value standing for "auto".
GAMMA_SRGB_VALUE = 0.0
AO_AUTO_VALUE = -1.0
#: Rays per vertex of the error view's reference (MIS; its noise is shown and taken out).
GUI_REFERENCE_RAYS = 512
#: Target mean error of the *Auto* button (:func:`shvis.accuracy.plan.plan`).
AUTO_TOL = 0.01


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
        self._fit_screen(*PREFERRED_SIZE)
        self.setAcceptDrops(True)
        self.model = model or SceneModel()
        self.settings = settings or QSettings("shvis", "workbench")
        self.plotter = QtInteractor(self)
        self.setCentralWidget(self.plotter.interactor)
        self.view = SceneView(self.model, self.plotter)
        self.jobs: list[BakeJob] = []
        self.tracing: TaskJob | None = None  # the reference trace under way, if any
        self.panels = {}
        self._build_panels()
        self._build_toolbar()
        self._build_menus()
        self._build_status()
        self.interaction = Interaction(self.model, self.view)
        for name in ("light", "display", "meshes", "environment"):
            getattr(self.model.events, name).connect(self._sync_controls)
        self._sync_controls()
        self._restore()

    # ------------------------------------------------------------------ layout
    def _fit_screen(self, width: int, height: int) -> None:
        """Open at ``width x height``, or 90 % of the screen's free area if smaller."""
        screen = self.screen() if hasattr(self, "screen") else None
        if screen is not None:
            free = screen.availableGeometry()
            width = min(width, int(0.9 * free.width()))
            height = min(height, int(0.9 * free.height()))
        self.resize(width, height)

    def _build_panels(self) -> None:
        right, bottom = Qt.RightDockWidgetArea, Qt.BottomDockWidgetArea
        layout = [
            (LobesPanel, right),
            (AccuracyPanel, right),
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
        self.panels[AccuracyPanel.title].trace_button.clicked.connect(
            lambda _=False: self.trace_reference()
        )
        for dock in docks[right][1:]:
            self.tabifyDockWidget(docks[right][0], dock)
        docks[right][0].raise_()
        self.mesh_list = MeshListPanel(self.model, self.frame_selected, self.bake_dialog, self)
        self.log = LogPanel(self)
        self.lamp_panel = LampPanel(self.model, self)
        left = self._dock(self.mesh_list, Qt.LeftDockWidgetArea)
        self.tabifyDockWidget(left, self._dock(self.log, Qt.LeftDockWidgetArea))
        self.tabifyDockWidget(left, self._dock(self.lamp_panel, Qt.LeftDockWidgetArea))
        left.raise_()
        first, *others = docks[bottom]
        compact = self.width() < COMPACT_WIDTH  # a small screen: the view keeps its room
        for dock in others:
            if compact:
                self.tabifyDockWidget(docks[bottom][0], dock)
            else:
                self.splitDockWidget(first, dock, Qt.Horizontal)
                first = dock
        docks[bottom][0].raise_()
        # the view gets about half the width and two thirds of the height
        w, h = self.width(), self.height()
        self.resizeDocks([left, docks[right][0]], [w // 5, w // 4], Qt.Horizontal)
        self.resizeDocks([docks[bottom][0]], [int(h * (0.3 if compact else 0.36))], Qt.Vertical)

    def _dock(self, widget: QWidget, area) -> QDockWidget:
        dock = QDockWidget(widget.title, self)
        dock.setObjectName(type(widget).__name__)
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        return dock

    def _build_toolbar(self) -> None:
        files = self.addToolBar("Files")
        files.setObjectName("FilesToolbar")
        self._action(files, "Open mesh", self.open_mesh_dialog)
        self._action(files, "Open env", self.open_env_dialog).setToolTip("Open environment")
        self._action(files, "Bake...", self.bake_dialog)
        files.addSeparator()
        group = QActionGroup(self)
        self.mode_actions = {}
        for mode, text in (
            ("camera", "Camera"),
            ("environment", "Rotate env"),
            ("object", "Move object"),
        ):
            action = QAction(text, self, checkable=True)
            action.triggered.connect(lambda _=False, m=mode: self.interaction.set_mode(m))
            group.addAction(action)
            files.addAction(action)
            self.mode_actions[mode] = action
        self.mode_actions["camera"].setChecked(True)
        files.addSeparator()
        self._action(files, "Reset", self.reset_camera).setToolTip("Reset camera (Home)")
        self._action(files, "Frame", self.frame_selected).setToolTip("Frame selected (Ctrl+F)")
        light_bar = self.addToolBar("Light")
        light_bar.setObjectName("LightToolbar")
        self.addToolBarBreak()
        bar = self.addToolBar("Display")
        bar.setObjectName("DisplayToolbar")
        self.lmax_box = QSpinBox()
        self.lmax_box.valueChanged.connect(lambda v: self._change(lmax=v))
        self.exposure_box = QDoubleSpinBox()
        self.exposure_box.setRange(-20, 20)
        self.exposure_box.setSingleStep(0.5)
        self.exposure_box.setDecimals(2)
        self.exposure_box.valueChanged.connect(lambda v: self._change(exposure=v))
        self.gamma_box = QDoubleSpinBox()
        self.gamma_box.setRange(GAMMA_SRGB_VALUE, 4.0)
        self.gamma_box.setSingleStep(0.1)
        self.gamma_box.setSpecialValueText("sRGB")
        self.gamma_box.valueChanged.connect(
            lambda v: self._change(gamma=SRGB if v <= GAMMA_SRGB_VALUE else v)
        )
        self.operator_box = QComboBox()
        self.operator_box.addItems(OPERATORS)
        self.operator_box.currentTextChanged.connect(lambda t: self._change(operator=t))
        self.mode_box = QComboBox()
        self.mode_box.setEditable(True)
        self.mode_box.activated.connect(lambda _: self._change(mode=self.mode_box.currentText()))
        self.mode_box.lineEdit().returnPressed.connect(
            lambda: self._change(mode=self.mode_box.currentText())
        )
        self.scale_box = QDoubleSpinBox()
        self.scale_box.setRange(0.0, 100.0)
        self.scale_box.setSingleStep(0.1)
        self.scale_box.valueChanged.connect(lambda v: self._change(sh_scale=v))
        self.ao_box = QDoubleSpinBox()
        self.ao_box.setRange(AO_AUTO_VALUE, 8.0)
        self.ao_box.setSpecialValueText("auto")
        self.ao_box.valueChanged.connect(
            lambda v: self._change(ao_exponent=AUTO if v <= AO_AUTO_VALUE else v)
        )
        self.lights_box = QSpinBox()
        self.lights_box.setRange(0, MAX_LIGHTS)
        self.lights_box.setSpecialValueText("none")
        self.lights_box.setToolTip("Suns and lamps taken out of the map as shadowed lights")
        self.lights_box.valueChanged.connect(self.model.set_max_lights)
        self.yaw = QSlider(Qt.Horizontal)
        self.yaw.setRange(-180, 180)
        self.pitch = QSlider(Qt.Horizontal)
        self.pitch.setRange(-90, 90)
        for s in (self.yaw, self.pitch):
            s.setFixedWidth(90)
            s.valueChanged.connect(
                lambda _: self.model.set_env_angles(
                    self.yaw.value(), self.pitch.value(), self.model.env_angles[2]
                )
            )
        self.mode_box.setMinimumContentsLength(8)
        for toolbar, label, widget in (
            (bar, "mode", self.mode_box),
            (bar, "lmax", self.lmax_box),
            (bar, "lights", self.lights_box),
            (bar, "EV", self.exposure_box),
            (bar, "gamma", self.gamma_box),
            (bar, "tonemap", self.operator_box),
            (light_bar, "SH scale", self.scale_box),
            (light_bar, "AO^k", self.ao_box),
            (light_bar, "yaw", self.yaw),
            (light_bar, "pitch", self.pitch),
        ):
            toolbar.addWidget(QLabel(f" {label} "))
            toolbar.addWidget(widget)
        self.auto_action = self._action(bar, "Auto", self.auto_plan)
        self.auto_action.setToolTip(
            f"Choose the cheapest light model within {AUTO_TOL:.0%} mean error and bake it"
        )
        self.toolbar_controls = (
            self.mode_box, self.lmax_box, self.exposure_box, self.gamma_box,
            self.operator_box, self.scale_box, self.ao_box, self.lights_box, self.yaw,
            self.pitch,
        )  # fmt: skip

    def _build_menus(self) -> None:
        file_menu = self.menuBar().addMenu("&File")
        self._action(file_menu, "Open &mesh...", self.open_mesh_dialog, "Ctrl+O")
        self._action(file_menu, "Open &environment...", self.open_env_dialog, "Ctrl+E")
        self._action(file_menu, "Load camera &response curve (.m)...", self.open_response_dialog)
        self._action(file_menu, "Clear response curve", lambda: self._change(response=None))
        self.recent_menu = file_menu.addMenu("Recent files")
        self._build_import_menu(file_menu.addMenu("Mesh &import"))
        self._action(file_menu, "Save window &screenshot...", self.screenshot_dialog)
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", self.close, "Ctrl+Q")
        bake_menu = self.menuBar().addMenu("&Bake")
        self._action(bake_menu, "&Bake selected mesh...", self.bake_dialog, "Ctrl+B")
        view_menu = self.menuBar().addMenu("&View")
        self._action(view_menu, "&Reset camera", self.reset_camera, "Home")
        self._action(view_menu, "&Frame selected", self.frame_selected, "Ctrl+F")
        self._action(view_menu, "&Trace reference (error view)", self.trace_reference, "Ctrl+R")
        self.neighbours_action = self._action(
            view_menu,
            "Objects &light each other",
            lambda: self.model.set_neighbours(self.neighbours_action.isChecked()),
            "Ctrl+L",
        )
        self.neighbours_action.setCheckable(True)
        self.neighbours_action.setChecked(self.model.neighbours)
        view_menu.addSeparator()
        for dock in self.findChildren(QDockWidget):
            view_menu.addAction(dock.toggleViewAction())
        self._refresh_recent()

    def _build_import_menu(self, menu) -> None:
        """Orientation and up axis applied to meshes opened from now on."""
        self.import_actions: dict[tuple[str, str], QAction] = {}
        for key, choices, label in (
            ("orient", ORIENT_MODES, "orientation"),
            ("up", UP_AXES, "up axis"),
        ):
            menu.addSection(label)
            group = QActionGroup(self)
            for choice in choices:
                action = QAction(f"{label}: {choice}", self, checkable=True)
                action.triggered.connect(
                    lambda _=False, k=key, c=choice: self.set_import_options(**{k: c})
                )
                group.addAction(action)
                menu.addAction(action)
                self.import_actions[(key, choice)] = action
        self.set_import_options()

    def set_import_options(self, orient: str | None = None, up: str | None = None) -> None:
        """Set how meshes are opened (``--orient`` / ``--up`` of the CLI); None keeps."""
        options = getattr(self, "import_options", {"orient": "auto", "up": "y"})
        if orient is not None and orient not in ORIENT_MODES:
            raise ValueError(f"orient must be one of {', '.join(ORIENT_MODES)}, got {orient!r}")
        if up is not None and up not in UP_AXES:
            raise ValueError(f"up must be one of {', '.join(UP_AXES)}, got {up!r}")
        self.import_options = {
            "orient": orient or options["orient"],
            "up": up or options["up"],
        }
        for (key, choice), action in self.import_actions.items():
            action.setChecked(self.import_options[key] == choice)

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
    def _change(self, **changes) -> bool:
        """Ask the model for a display change; a refusal opens a dialog, nothing changes."""
        try:
            self.model.set_display(**changes)
        except ValueError as exc:
            self.show_error("Display", str(exc))
            self._sync_controls()
            return False
        if self.model.display.parsed.kind == "error":
            self.trace_reference(missing_only=True)
        return True

    def _sync_controls(self) -> None:
        """Every toolbar control shows the model's value (whoever changed it)."""
        d = self.model.display
        modes = [*PLAIN_MODES, *(f"band:{band}" for band in range(d.lmax + 1))]
        if d.mode not in modes:
            modes.append(d.mode)
        values = (
            (self.lmax_box, d.lmax),
            (self.exposure_box, d.exposure),
            (self.gamma_box, GAMMA_SRGB_VALUE if d.gamma == SRGB else d.gamma),
            (self.scale_box, d.sh_scale),
            (self.ao_box, AO_AUTO_VALUE if d.ao_exponent == AUTO else d.ao_exponent),
            (self.lights_box, self.model.max_lights),
        )
        yaw, pitch, _ = self.model.env_angles
        controls = self.toolbar_controls
        for widget in controls:
            widget.blockSignals(True)
        try:
            self.lmax_box.setRange(0, self.model.max_lmax)
            for widget, value in values:
                widget.setValue(value)
            self.operator_box.setCurrentText(d.operator)
            self.operator_box.setEnabled(d.response is None)
            self.gamma_box.setEnabled(d.response is None)
            if [self.mode_box.itemText(i) for i in range(self.mode_box.count())] != modes:
                self.mode_box.clear()
                self.mode_box.addItems(modes)
            self.mode_box.setCurrentText(d.mode)
            self.yaw.setValue(int(round(yaw)))
            self.pitch.setValue(int(round(pitch)))
        finally:
            for widget in controls:
                widget.blockSignals(False)

    def update_status(self) -> None:
        """Frame time, vertices, coefficients and the current error estimate."""
        verts = sum(m.baked.n_points for m in self.model.meshes)
        n = (self.model.lmax + 1) ** 2
        text = (
            f"frame {self.view.frame_seconds() * 1e3:.1f} ms | {verts:,} vertices | "
            f"lmax {self.model.lmax}: {n} coefficients"
        )
        choice = self.model.band_choice() if self.model.environment is not None else None
        if self.model.max_lights:  # the band count's figure is pure SH's: not what is shown
            text += f" | {len(self.model.lights())} light(s) out of the map (Accuracy panel)"
        elif choice is not None and self.model.lmax in choice.errors:
            mean, worst = choice.errors[self.model.lmax]
            text += f" | unshadowed SH irradiance error mean {mean:.2%}, max {worst:.2%}"
        self.status_label.setText(text)

    # ------------------------------------------------------------------ files
    def show_error(self, title: str, message: str) -> None:
        """A modal error dialog (stderr in batch runs); the scene is left as it was."""
        self.errors.append(f"{title}: {message}")
        self.log.add("error", f"{title}: {message}")
        self.statusBar().showMessage(f"{title}: {message}", 10000)
        if self.batch:
            print(f"shvis: {title}: {message}", file=sys.stderr)
            return
        QMessageBox.critical(self, title, message)

    def warn(self, message: str) -> None:
        """A warning for the log dock and, for ten seconds, the status bar."""
        self.log.add("warning", message)
        self.statusBar().showMessage(message, 10000)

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

    def open_response_dialog(self) -> None:
        """Ask for an HDR Shop camera response curve (.m) and tonemap with it."""
        path, _ = QFileDialog.getOpenFileName(
            self, "Load camera response curve", "", "Response curves (*.m);;All files (*)"
        )
        if path:
            self.open_response(path)

    def open_response(self, path: str) -> bool:
        """Tonemap objects and sky with the curve in ``path``; a bad file changes nothing."""
        try:
            curve = CameraResponse.load(path)
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open response curve", str(exc))
            return False
        return self._change(response=curve)

    def open_environment(self, path: str) -> bool:
        """Load an EXR/.hdr; on failure show the error and keep the current environment."""
        try:
            with warnings.catch_warnings(record=True) as seen:
                warnings.simplefilter("always")
                env = Environment.load(path)
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open environment", str(exc))
            return False
        for w in seen:
            self.warn(str(w.message))
        self.model.set_environment(env)
        self._remember(path)
        return True

    def open_mesh(
        self, path: str, settings: BakeSettings | None = None
    ) -> BakeJob | MeshEntry | None:
        """Open a mesh; None (and a dialog) on bad input.

        A shvis bake (``.vtp``) joins the scene as it is; any other mesh is read and baked
        off the GUI thread (a :class:`BakeJob`) and joins when done; a file that cannot be
        read then gets its dialog.
        """
        if not Path(path).is_file():
            self.show_error("Cannot open mesh", f"{path}: no such file")
            return None
        try:
            baked = self._existing_bake(path) if settings is None else None
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open mesh", str(exc))
            return None
        self._remember(path)
        name = Path(path).name.removesuffix(".vtp").removesuffix(".baked")
        if baked is not None:
            entry = MeshEntry(name, baked, path)
            try:
                self.model.add_mesh(entry)
            except Exception as exc:  # the model is as it was; say why
                self.show_error("Cannot show the bake", f"{path}: {exc}")
                return None
            return entry
        options = dict(self.import_options)
        return self.start_bake(
            lambda: load_mesh(path, warn=False, **options), Path(path).stem, settings, source=path
        )

    @staticmethod
    def _existing_bake(path: str):
        """The bake held in a ``.vtp`` written by shvis, or None for any other file."""
        from shvis.bake.cache import load_baked

        if Path(path).suffix.lower() != ".vtp" or not Path(path).exists():
            return None
        try:
            return load_baked(path)
        except ValueError:
            return None  # a plain .vtp mesh: bake it

    def start_bake(
        self,
        mesh,
        name: str,
        settings: BakeSettings | None = None,
        source=None,
        replace: int | None = None,
        entry_options: dict | None = None,
    ) -> BakeJob:
        """Bake ``mesh`` (a PolyData, or a loader run in the job) with a progress dialog.

        ``entry_options``: more :class:`MeshEntry` fields (``translation``, ``materials``).
        """
        settings = (settings or self.default_bake()).validate()
        job = BakeJob(mesh, name, settings, self)
        dialog = BakeProgressDialog(job, name, self)
        job.warned.connect(self.warn)

        def done(baked) -> None:
            try:
                entry = MeshEntry(
                    name, baked, source, warnings=tuple(job.warnings), **(entry_options or {})
                )
                if replace is None:
                    self.model.add_mesh(entry)
                else:
                    self.model.replace_mesh(replace, entry)
            except Exception as exc:  # the model is as it was; say why
                self.show_error("Cannot show the bake", f"{name}: {exc}")
            finally:
                self.bake_finished.emit()

        job.succeeded.connect(done)
        job.failed.connect(
            lambda msg: self.show_error(
                "Cannot open mesh" if job.stage == "load" else "Bake failed", msg
            )
        )
        job.failed.connect(lambda _: self.bake_finished.emit())
        job.cancelled.connect(self.bake_finished.emit)
        job.finished.connect(lambda: self.jobs.remove(job) if job in self.jobs else None)
        self.jobs.append(job)
        self._progress = dialog
        dialog.show()
        job.start()
        return job

    def start_task(self, work, name: str, verb: str) -> TaskJob:
        """Run ``work(progress, cancel)`` off the GUI thread with a progress dialog."""
        job = TaskJob(work, name, self)
        dialog = BakeProgressDialog(job, name, self, verb=verb)
        job.failed.connect(lambda msg: self.show_error(verb.split()[0], msg))
        job.finished.connect(lambda: self.jobs.remove(job) if job in self.jobs else None)
        for signal in (job.succeeded, job.failed, job.cancelled):
            signal.connect(lambda *_: self.bake_finished.emit())
        self.jobs.append(job)
        self._progress = dialog
        dialog.show()
        job.start()
        return job

    def start_keyframe_bake(
        self, mesh, part: int, hinge, angles, settings: BakeSettings, name: str, pose: float = 0.0
    ) -> TaskJob:
        """Bake ``mesh`` at every ``angles`` of ``part`` about ``hinge`` off the GUI thread.

        The keyframed mesh joins the scene posed at ``pose`` (the pose slider moves it).
        """
        from dataclasses import asdict

        from shvis.bake.keyframes import bake_keyframes

        def work(progress, cancel):
            def each(done, total):
                if cancel():
                    raise BakeCancelled("bake cancelled")
                progress(done, total)

            return bake_keyframes(mesh, part, hinge, angles, progress=each, **asdict(settings))

        def done(keyframes) -> None:
            try:
                self.model.add_mesh(MeshEntry(name, None, keyframes=keyframes, pose=pose))
            except Exception as exc:  # the model is as it was; say why
                self.show_error("Cannot show the bake", f"{name}: {exc}")

        job = self.start_task(work, name, "Baking keyframes of")
        job.succeeded.connect(done)
        return job

    def trace_reference(self, missing_only: bool = False) -> TaskJob | None:
        """Ray-trace every mesh's reference irradiance at the current orientation.

        The error view and the Accuracy panel compare with it; the lamp, if on, is in it.
        With ``missing_only`` only
        meshes without a current reference are traced (None when there are none).
        A reference finished after the orientation changed is dropped as stale.
        """
        if self.model.environment is None or not self.model.meshes:
            self.show_error("Reference", "open a mesh and an environment first")
            return None
        running = self.tracing if self.tracing is not None and self.tracing.isRunning() else None
        if missing_only and running is not None:
            return running  # the one under way traces them
        todo = [
            i
            for i in range(len(self.model.meshes))
            if not missing_only or self.model.reference(i) is None
        ]
        if not todo:
            return None
        env, lamps = self.model.oriented_environment(), self.model.lamps
        entries = [self.model.meshes[i] for i in todo]
        keys = [self.model.reference_key(i) for i in todo]
        total = sum(e.baked.n_points for e in entries)

        def work(progress, cancel):
            done, out = 0, []
            for entry in entries:
                to_mesh = entry.rotation.T
                seen = [lamp.transformed(to_mesh, -to_mesh @ entry.translation) for lamp in lamps]
                ref = reference_irradiance(
                    entry.baked,
                    env.rotated(entry.rotation.T),
                    rays=GUI_REFERENCE_RAYS,
                    lights=seen,
                    progress=lambda d, _t, base=done: progress(base + d, total),
                    cancel=cancel,
                )
                done += entry.baked.n_points
                out.append(ref)
            return out

        def done(references) -> None:
            for i, key, ref in zip(todo, keys, references, strict=True):
                if i < len(self.model.meshes) and self.model.reference_key(i) == key:
                    self.model.set_reference(i, ref)
                else:
                    self.warn("the orientation changed while tracing: reference dropped")

        job = self.start_task(work, f"{len(todo)} mesh(es)", "Tracing the reference of")
        job.succeeded.connect(done)
        self.tracing = job
        return job

    def auto_plan(self) -> TaskJob | None:
        """Plan the cheapest model within :data:`AUTO_TOL` for the selected mesh, apply it.

        :func:`shvis.accuracy.plan.plan` on the mesh under the current orientation; then the
        lights are taken out, the mesh re-baked with the chosen rays and scheme, and lmax set.
        """
        from shvis.accuracy.plan import plan

        entry, index = self.model.selected_mesh(), self.model.selected
        if entry is None or self.model.environment is None:
            self.show_error("Auto", "open a mesh and an environment first")
            return None
        env = self.model.oriented_environment().rotated(entry.rotation.T)

        def work(progress, cancel):
            progress(0, entry.baked.n_points)
            return plan(entry.baked, env, AUTO_TOL, max_lights=MAX_LIGHTS)

        def apply(result) -> None:
            c = result.candidate
            self.log.add("info", f"Auto: {result.summary()}")
            self.statusBar().showMessage(f"Auto: {c.describe()}", 15000)
            self.model.set_max_lights(len(result.lights))
            settings = BakeSettings(c.lmax, "shadowed", c.rays, result.seed, c.scheme)
            bake = self.start_bake(entry.baked, entry.name, settings, entry.source, replace=index)
            bake.succeeded.connect(lambda _: self.model.set_lmax(c.lmax))

        job = self.start_task(work, entry.name, "Planning")
        job.succeeded.connect(apply)
        self.last_plan_job = job
        return job

    def bake_dialog(self) -> BakeJob | None:
        """Re-bake the selected mesh with chosen settings; Cancel keeps the old result."""
        entry = self.model.selected_mesh()
        if entry is None:
            self.show_error("Bake", "no mesh selected: open one first")
            return None
        dialog = BakeSettingsDialog(self.default_bake(), parent=self)
        if dialog.exec_() != BakeSettingsDialog.Accepted:
            return None
        return self.start_bake(
            entry.baked, entry.name, dialog.settings(), entry.source, replace=self.model.selected
        )

    def default_bake(self) -> BakeSettings:
        """:data:`GUI_BAKE` at the live band limit."""
        return replace(GUI_BAKE, lmax=self.model.lmax)

    def screenshot_dialog(self) -> None:
        """Ask for a PNG path and save the window there."""
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "shvis.png", "PNG (*.png)")
        if path:
            self.save_screenshot(path)

    def reset_camera(self) -> None:
        """Every mesh in view, from where the camera looks now (Home)."""
        self.plotter.reset_camera()

    def frame_selected(self) -> None:
        """The selected mesh fills the view, seen from the same direction (Ctrl+F)."""
        index = self.model.selected
        if index is None or index >= len(self.view.meshes):
            self.reset_camera()
            return
        self.plotter.reset_camera(bounds=self.view.meshes[index].actor.GetBounds())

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
        """The saved size, place and dock layout, kept inside the screen's free area."""
        geometry = self.settings.value("window_geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
            self._fit_screen(self.width(), self.height())
        state = self.settings.value("window_state")
        if state is not None:
            self.restoreState(state)

    def closeEvent(self, event) -> None:
        """Stop jobs, save the layout, release panels and plotters."""
        self.settings.setValue("window_state", self.saveState())
        self.settings.setValue("window_geometry", self.saveGeometry())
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
