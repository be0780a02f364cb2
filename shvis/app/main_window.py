"""The workbench window: the PyVista view in the middle, panels docked around it.

Menus and the toolbars only call the model (or start jobs: :mod:`shvis.app.jobs`); the
view, the panels and the display toolbars (:mod:`shvis.app.display_controls`) follow the
model's events. A bad file opens a dialog and leaves the scene as it was; bakes go to the
cache folder, never next to the user's files.
"""

from __future__ import annotations

import sys
import traceback
import warnings
from pathlib import Path
from types import TracebackType

import pyvista as pv
from PyQt5.QtCore import QEvent, QObject, QSettings, Qt, QTimer
from PyQt5.QtGui import QKeySequence
from PyQt5.QtWidgets import (
    QAction,
    QActionGroup,
    QApplication,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QWidget,
)
from pyvistaqt import QtInteractor

from shvis.accuracy.plan import Plan
from shvis.app.auto_target import AutoTargetControls
from shvis.app.bake_job import BakeJob
from shvis.app.dialogs import BakeSettingsDialog
from shvis.app.display_controls import DisplayControls, LightControls
from shvis.app.interaction import Interaction
from shvis.app.jobs import AutoTarget, Jobs
from shvis.app.lamp_panel import LampPanel
from shvis.app.log_panel import LogPanel
from shvis.app.mesh_list import MeshListPanel
from shvis.app.model import MeshEntry, SceneModel
from shvis.app.panels.accuracy import AccuracyPanel
from shvis.app.panels.ao import AOPanel
from shvis.app.panels.benchmarks import BenchmarksPanel
from shvis.app.panels.lobes import LobesPanel
from shvis.app.panels.samples import SamplesPanel
from shvis.app.panels.sparsity import SparsityPanel
from shvis.app.panels.spectrum import SpectrumPanel
from shvis.app.session import SUFFIX as SESSION_SUFFIX
from shvis.app.session import load_session, save_session
from shvis.app.undo import UndoStack
from shvis.app.view import SceneView
from shvis.app.warning_relay import WarningRelay
from shvis.bake.cache import load_baked
from shvis.bake.settings import BakeSettings
from shvis.io_utils import atomic_path
from shvis.lighting import Environment
from shvis.lighting.hdr_io import HDR_SUFFIXES
from shvis.lighting.tonemap import CameraResponse
from shvis.mesh import load_mesh
from shvis.mesh.io import MESH_SUFFIXES
from shvis.mesh.orient import ORIENT_MODES, UP_AXES
from shvis.render.gl import render_checked
from shvis.render.scene import save_screenshot
from shvis.shading.display import PLAIN_MODES

MAX_RECENT = 8
#: Size the window asks for; it takes 90 % of the screen's free area when that is less.
PREFERRED_SIZE = (1500, 950)
#: Narrower than this (a 1280 x 720 screen), every panel is a tab of the right column: in
#: a bottom row of their own their plots would get under 100 px of height.
COMPACT_WIDTH = 1400
#: Milliseconds between looks at the shadows traced in the background after a turn.
REFINE_MS = 30
#: The mouse modes: toolbar text, shortcut, tooltip.
MOUSE_MODES = {
    "camera": ("Camera", "Alt+C", "drag to orbit, click to pick a mesh and a vertex"),
    "environment": ("Rotate env", "Alt+E", "drag to turn the environment (yaw, pitch)"),
    "object": ("Move object", "Alt+O", "left drag turns, middle drag moves the selected mesh"),
}
#: The plain display modes get Alt+1, Alt+2, ... in this order (View > Display mode).
DISPLAY_MODE_KEYS = tuple(f"Alt+{k + 1}" for k in range(len(PLAIN_MODES)))


class MainWindow(QMainWindow):
    """The shvis workbench."""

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
        self.model = model or SceneModel(auto_lights=True)
        self.settings = settings or QSettings("shvis", "workbench")
        self.plotter = QtInteractor(self)
        self.setCentralWidget(self.plotter.interactor)
        self.view = SceneView(self.model, self.plotter)
        #: Undo and redo of display, angle, pose and lamp changes (Edit menu).
        self.undo_stack = UndoStack(self.model)
        self._mouse_held = False  # a button held anywhere in the app: one undo step
        self.jobs = Jobs(self.model, self)
        #: The notice of the last *Auto* that missed its target (non-modal), if any.
        self.auto_notice: QMessageBox | None = None
        self.jobs.error.connect(self.show_error)
        self.jobs.warning.connect(self.warn)
        self.jobs.planned.connect(self._show_plan)
        self.panels = {}
        self._build_panels()
        self._build_toolbars()
        self._build_menus()
        self._build_status()
        #: Python warnings raised while the window runs (any thread) go to the Log.
        self.warning_relay = WarningRelay(self)
        self.warning_relay.warned.connect(self.warn)
        self.warning_relay.install()
        self.interaction = Interaction(self.model, self.view)
        self._restore()
        self._say_lights()  # the environment the scene came with
        QApplication.instance().installEventFilter(self)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        """A mouse button held (a slider or a view drag) makes its changes one undo step."""
        kind = event.type()
        if kind == QEvent.MouseButtonPress and not self._mouse_held:
            self._mouse_held = True
            self.undo_stack.begin_group()
        elif kind == QEvent.MouseButtonRelease and self._mouse_held:
            self._mouse_held = False
            self.undo_stack.end_group()
        return False

    def undo(self) -> bool:
        """Undo the last display, angle, pose or lamp change (Ctrl+Z); False: none."""
        return self.undo_stack.undo()

    def redo(self) -> bool:
        """Redo the last undone change (Ctrl+Shift+Z); False: none."""
        return self.undo_stack.redo()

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
        compact = self.width() < COMPACT_WIDTH  # a small screen: the view keeps its room
        right = Qt.RightDockWidgetArea
        bottom = right if compact else Qt.BottomDockWidgetArea
        layout = [
            (LobesPanel, right),
            (AccuracyPanel, right),
            (SpectrumPanel, right),
            (BenchmarksPanel, right),
            (SparsityPanel, bottom),
            (AOPanel, bottom),
            (SamplesPanel, bottom),
        ]
        docks = {Qt.RightDockWidgetArea: [], Qt.BottomDockWidgetArea: []}
        for cls, area in layout:
            panel = cls(self.model, self)
            dock = QDockWidget(cls.title, self)
            dock.setObjectName(cls.__name__)
            dock.setWidget(panel)
            self.addDockWidget(area, dock)
            docks[area].append(dock)
            self.panels[cls.title] = panel
            panel.failed.connect(self.report_failure)
        self.panels[AccuracyPanel.title].trace_button.clicked.connect(
            lambda _=False: self.jobs.trace_reference()
        )
        for dock in docks[right][1:]:
            self.tabifyDockWidget(docks[right][0], dock)
        docks[right][0].raise_()
        self.mesh_list = MeshListPanel(self.model, self.frame_selected, self.bake_dialog, self)
        self.mesh_list.refused.connect(self.show_error)
        self.log = LogPanel(self)
        self.lamp_panel = LampPanel(self.model, self)
        self.lamp_panel.refused.connect(self.show_error)
        left = self._dock(self.mesh_list, Qt.LeftDockWidgetArea)
        self.tabifyDockWidget(left, self._dock(self.log, Qt.LeftDockWidgetArea))
        self.tabifyDockWidget(left, self._dock(self.lamp_panel, Qt.LeftDockWidgetArea))
        left.raise_()
        w, h = self.width(), self.height()
        self.resizeDocks([left, docks[right][0]], [w // 5, w // 4], Qt.Horizontal)
        if compact:
            return
        first, *others = docks[bottom]
        for dock in others:
            self.splitDockWidget(first, dock, Qt.Horizontal)
            first = dock
        docks[bottom][0].raise_()
        # the view gets about half the width and two thirds of the height
        self.resizeDocks([docks[bottom][0]], [int(h * 0.36)], Qt.Vertical)

    def _dock(self, widget: QWidget, area) -> QDockWidget:
        dock = QDockWidget(widget.title, self)
        dock.setObjectName(type(widget).__name__)
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        return dock

    def _build_toolbars(self) -> None:
        """Files and mouse modes, then the model's display toolbars (and *Auto*)."""
        files = self.addToolBar("Files")
        files.setObjectName("FilesToolbar")
        self._action(files, "Open mesh", self.open_mesh_dialog).setToolTip(
            "Open a mesh file (Ctrl+O): read and baked in the background"
        )
        self._action(files, "Open env", self.open_env_dialog).setToolTip(
            "Open an environment map, EXR or .hdr (Ctrl+E)"
        )
        self._action(files, "Bake...", self.bake_dialog).setToolTip(
            "Bake the selected mesh again with chosen settings (Ctrl+B)"
        )
        files.addSeparator()
        group = QActionGroup(self)
        self.mode_actions = {}
        for mode, (text, key, tip) in MOUSE_MODES.items():
            action = QAction(text, self, checkable=True)
            action.setShortcut(key)
            action.setToolTip(f"{text} mode ({key}): {tip}")
            action.triggered.connect(lambda _=False, m=mode: self.interaction.set_mode(m))
            group.addAction(action)
            files.addAction(action)
            self.mode_actions[mode] = action
        self.mode_actions["camera"].setChecked(True)
        files.addSeparator()
        self._action(files, "Reset", self.reset_camera).setToolTip("Reset camera (Home)")
        self._action(files, "Frame", self.frame_selected).setToolTip("Frame selected (Ctrl+F)")
        self.light_controls = LightControls(self.model, self)
        self.addToolBar(self.light_controls)
        self.addToolBarBreak()
        self.display_controls = DisplayControls(self.model, self)
        self.addToolBar(self.display_controls)
        for controls in (self.light_controls, self.display_controls):
            controls.refused.connect(self.show_error)
            controls.changed.connect(self._display_changed)
        self.auto_action = self._action(self.display_controls, "Auto", self.jobs.auto_plan)
        self.auto_target = AutoTargetControls(self.jobs.auto_target, self)
        self.auto_target.changed.connect(self._set_auto_target)
        self.display_controls.addWidget(self.auto_target)
        self._set_auto_target(self.jobs.auto_target)

    def _set_auto_target(self, target: AutoTarget) -> None:
        """What the next *Auto* plans for, and the button's tooltip saying it."""
        self.jobs.auto_target = target
        self.auto_action.setToolTip(
            f"Choose the cheapest light model within {target.describe()} and bake it"
        )

    def _build_menus(self) -> None:
        file_menu = self.menuBar().addMenu("&File")
        self._action(file_menu, "Open &mesh...", self.open_mesh_dialog, "Ctrl+O")
        self._action(file_menu, "Open &environment...", self.open_env_dialog, "Ctrl+E")
        self._action(file_menu, "Open sessio&n...", self.open_session_dialog, "Ctrl+Shift+O")
        self._action(file_menu, "Save sess&ion...", self.save_session_dialog, "Ctrl+S")
        self._action(file_menu, "Load camera &response curve (.m)...", self.open_response_dialog)
        self._action(
            file_menu, "Clear response curve", lambda: self.display_controls.apply(response=None)
        )
        self.recent_menu = file_menu.addMenu("Recent files")
        self._build_import_menu(file_menu.addMenu("Mesh &import"))
        self._action(file_menu, "Save window &screenshot...", self.screenshot_dialog)
        self._action(file_menu, "Save &view screenshot...", self.view_screenshot_dialog)
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", self.close, "Ctrl+Q")
        edit_menu = self.menuBar().addMenu("&Edit")
        self.undo_action = self._action(edit_menu, "&Undo", self.undo, QKeySequence.Undo)
        self.redo_action = self._action(edit_menu, "&Redo", self.redo, "Ctrl+Shift+Z")
        bake_menu = self.menuBar().addMenu("&Bake")
        self._action(bake_menu, "&Bake selected mesh...", self.bake_dialog, "Ctrl+B")
        view_menu = self.menuBar().addMenu("&View")
        self._action(view_menu, "&Reset camera", self.reset_camera, "Home")
        self._action(view_menu, "&Frame selected", self.frame_selected, "Ctrl+F")
        self._action(
            view_menu, "&Trace reference (error view)", self.jobs.trace_reference, "Ctrl+R"
        )
        self.neighbours_action = self._action(
            view_menu,
            "Objects &light each other",
            lambda: self.model.set_neighbours(self.neighbours_action.isChecked()),
            "Ctrl+L",
        )
        self.neighbours_action.setCheckable(True)
        self.neighbours_action.setChecked(self.model.neighbours)
        modes_menu = view_menu.addMenu("Display &mode")
        self.display_mode_actions = {}
        for mode, key in zip(PLAIN_MODES, DISPLAY_MODE_KEYS, strict=True):
            action = self._action(
                modes_menu, mode, lambda m=mode: self.display_controls.apply(mode=m), key
            )
            self.display_mode_actions[mode] = action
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
        self.refine_timer = QTimer(self)  # the shadows traced in the background after a turn
        self.refine_timer.timeout.connect(self.view.refine)
        self.refine_timer.start(REFINE_MS)

    # ------------------------------------------------------------------ state -> widgets
    def _display_changed(self) -> None:
        """The error view needs references: trace those missing (after a display change)."""
        if self.model.display.parsed.kind == "error":
            self.jobs.trace_reference(missing_only=True)

    def _show_plan(self, result: Plan) -> None:
        """What *Auto* chose: in full in the log, briefly in the status bar.

        A plan that misses its target says so in the status bar, as a log warning and in a
        non-modal notice (:attr:`auto_notice`): the most accurate model is applied instead.
        """
        if result.met:
            self.log.add("info", f"Auto: {result.summary()}")
            self.statusBar().showMessage(f"Auto: {result.candidate.describe()}", 15000)
            return
        e = result.chosen
        missed = (
            f"Auto: no model meets {self.jobs.auto_target.describe()}; the most accurate is "
            f"applied: {e.candidate.describe()}, predicted {e.error(result.metric):.2%} "
            f"{result.metric} error"
        )
        self.log.add("warning", f"{missed}. {result.summary()}")
        self.statusBar().showMessage(missed, 30000)
        self.auto_notice = QMessageBox(QMessageBox.Warning, "Auto missed its target", missed)
        self.auto_notice.setModal(False)
        self.auto_notice.show()

    def update_status(self) -> None:
        """Frame time, vertices, coefficients and the current error estimate."""
        verts = sum(m.baked.n_points for m in self.model.meshes)
        n = (self.model.lmax + 1) ** 2
        text = (
            f"frame {self.view.frame_seconds() * 1e3:.1f} ms | {verts:,} vertices | "
            f"lmax {self.model.lmax}: {n} coefficients"
        )
        shown = self.panels[AccuracyPanel.title].stats
        choice = self.model.band_choice() if self.model.environment is not None else None
        if "shown" in shown:  # the Accuracy panel's figures: the shown model, same reference
            mean, p99 = shown["shown"]
            vertex, _ = shown["shown vertex"]
            text += (
                f" | error of what is shown: mean {mean:.2%}, p99 {p99:.2%}, per vertex "
                f"{vertex:.2%} (Accuracy panel)"
            )
        elif self.model.max_lights:  # the band count's figure is pure SH's: not what is shown
            text += f" | {len(self.model.lights())} light(s) out of the map: Trace reference"
            text += " for their error (Accuracy panel)"
        elif choice is not None and self.model.lmax in choice.errors:
            mean, worst = choice.errors[self.model.lmax]
            text += (
                f" | SH truncation alone, unshadowed: mean {mean:.2%}, max {worst:.2%} "
                "(Trace reference for the shown model's error)"
            )
        rings = self.model.ringing()
        if rings is not None and rings.message():
            text += f" | {rings.message()} (Mode: ringing marks them)"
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

    def report_failure(self, message: str) -> None:
        """A part of the window (a panel's redraw) failed: logged, kept, no dialog.

        A redraw comes again with the next model event, so a dialog would come with each.
        """
        self.errors.append(message)
        self.log.add("error", message)
        self.statusBar().showMessage(message, 10000)
        if self.batch:
            print(f"shvis: {message}", file=sys.stderr)

    def unexpected_error(self, kind: type, exc: BaseException, trace: TracebackType) -> None:
        """``sys.excepthook`` while the window runs: a dialog and the log, not an abort.

        PyQt5 aborts the process on an exception left in a slot (a model observer, a
        button's handler) unless a hook is installed. The model's changes undo themselves
        when an observer fails, so the window goes on with the scene it had.
        """
        where = traceback.extract_tb(trace)[-1] if trace is not None else None
        at = f" ({Path(where.filename).name}:{where.lineno})" if where is not None else ""
        self.log.add("error", "".join(traceback.format_exception(kind, exc, trace)).rstrip())
        self.show_error("Unexpected error", f"{kind.__name__}: {exc}{at}")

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

    def open_session_dialog(self) -> None:
        """Ask for a session file (``.shvis.json``) and open it."""
        path, _ = QFileDialog.getOpenFileName(
            self, "Open session", "", f"shvis sessions (*{SESSION_SUFFIX});;All files (*)"
        )
        if path:
            self.open_session(path)

    def save_session_dialog(self) -> None:
        """Ask where to save the session and save it there."""
        path, _ = QFileDialog.getSaveFileName(
            self, "Save session", f"scene{SESSION_SUFFIX}", f"shvis sessions (*{SESSION_SUFFIX})"
        )
        if path:
            self.save_session(path)

    def camera(self) -> dict:
        """The view's camera: position, focal point, up (world units), view angle (degrees)."""
        cam = self.plotter.camera
        return {
            "position": list(cam.position),
            "focal_point": list(cam.focal_point),
            "view_up": list(cam.up),
            "view_angle": float(cam.view_angle),
        }

    def set_camera(self, camera: dict) -> None:
        """Place the view's camera as :meth:`camera` describes it."""
        cam = self.plotter.camera
        cam.position = camera["position"]
        cam.focal_point = camera["focal_point"]
        cam.up = camera["view_up"]
        cam.view_angle = camera["view_angle"]
        self.plotter.reset_camera_clipping_range()
        self.plotter.render()

    def open_session(self, path: str | Path) -> bool:
        """Open a session (:mod:`shvis.app.session`); a bad file keeps the scene (dialog).

        Its meshes are baked here, on the GUI thread: through the bake cache that is a read
        of each file; a bake the cache lacks is computed while the window waits.
        """
        if self.jobs.running:
            self.show_error("Cannot open session", "wait for the jobs under way to finish")
            return False
        try:
            camera = load_session(path, self.model)
        except (ValueError, OSError) as exc:
            self.show_error("Cannot open session", str(exc))
            return False
        if camera is not None:
            self.set_camera(camera)
        self.undo_stack.clear()  # a new scene: nothing before it to go back to
        self.log.add("info", f"opened the session {path}")
        return True

    def save_session(self, path: str | Path) -> bool:
        """Save the scene as a session file (written atomically); what is left out is said."""
        try:
            left_out = save_session(path, self.model, self.camera())
        except (ValueError, OSError) as exc:
            self.show_error("Cannot save session", str(exc))
            return False
        if left_out:
            self.warn(f"{path}: left out, not files a session can name: {', '.join(left_out)}")
        self.log.add("info", f"saved the session {path}")
        return True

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
        return self.display_controls.apply(response=curve)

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
        self._say_lights()
        self._remember(path)
        return True

    def _say_lights(self) -> None:
        """The light model chosen for the environment, if chosen automatically: log and status."""
        if self.model.auto_lights and self.model.lights_note:
            self.log.add("info", self.model.lights_note)
            self.statusBar().showMessage(self.model.lights_note, 15000)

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
        return self.jobs.start_bake(
            lambda: load_mesh(path, warn=False, **options),
            Path(path).stem,
            settings,
            source=path,
            entry_options={"load_options": options},
        )

    @staticmethod
    def _existing_bake(path: str) -> pv.PolyData | None:
        """The bake held in a ``.vtp`` written by shvis, or None for any other file."""
        if Path(path).suffix.lower() != ".vtp" or not Path(path).exists():
            return None
        try:
            return load_baked(path)
        except ValueError:
            return None  # a plain .vtp mesh: bake it

    def bake_dialog(self) -> BakeJob | None:
        """Re-bake the selected mesh with chosen settings; Cancel keeps the old result.

        With nothing selected the only mesh open is baked; among several, none is guessed.
        """
        index = self.model.selected
        if index is None and len(self.model.meshes) == 1:
            index = 0
        if index is None:
            self.show_error(
                "Bake",
                "no mesh selected: select one in the mesh list"
                if self.model.meshes
                else "no mesh open: open one first (File > Open mesh...)",
            )
            return None
        entry = self.model.meshes[index]
        dialog = BakeSettingsDialog(
            self.jobs.default_bake(), parent=self, n_vertices=entry.baked.n_points
        )
        if dialog.exec_() != BakeSettingsDialog.Accepted:
            return None
        return self.jobs.start_bake(
            entry.baked, entry.name, dialog.settings(), entry.source, replace=index
        )

    def screenshot_dialog(self) -> None:
        """Ask for a PNG path and save the window there."""
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "shvis.png", "PNG (*.png)")
        if path:
            self.save_screenshot(path)

    def view_screenshot_dialog(self) -> None:
        """Ask for a PNG path and save the 3-D view alone there."""
        path, _ = QFileDialog.getSaveFileName(
            self, "Save view screenshot", "shvis-view.png", "PNG (*.png)"
        )
        if path:
            self.save_view_screenshot(path)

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
        self.flush_panels()
        self.view.finish_refinement()  # the picture as it ends up, not a turn's estimate
        render_checked(self.plotter)  # a shader that did not compile raises: no image
        path = Path(path)
        with atomic_path(path) as tmp:
            if not self.grab().save(str(tmp), "PNG"):
                raise OSError(f"{path}: could not write the screenshot")
        return path

    def save_view_screenshot(self, path: str | Path) -> Path:
        """The 3-D view alone (no panels), at the view's size, as a PNG written atomically."""
        return save_screenshot(self.plotter, path)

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
        QApplication.instance().removeEventFilter(self)
        self.undo_stack.disconnect()
        self.jobs.stop()
        self.timer.stop()
        self.warning_relay.uninstall()
        for dock in self.findChildren(QDockWidget):
            widget: QWidget = dock.widget()
            widget.close()
        self.light_controls.close()
        self.display_controls.close()
        self.view.disconnect()
        self.plotter.close()
        super().closeEvent(event)
