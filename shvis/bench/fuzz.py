"""A seeded random interaction of the real workbench: every control, drag, pick and bake.

:func:`run_fuzz` drives a :class:`~shvis.app.main_window.MainWindow` the way a restless
user would -- toolbar controls through their widgets, mouse drags through VTK's
interactor events, picks, bakes at lmax 0..4 (some cancelled at once), meshes added and
removed, bad files, response curves -- and records, per action, whether it raised, the
process' resident memory afterwards and the frame time. Bad input is expected to end in
an error message (``window.errors``), never in an exception. Used by the test suite
(~200 actions) and by ``shvis bench app --fuzz N``.
"""

from __future__ import annotations

import random
import sys
import time
import traceback
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shvis.bake.settings import BakeSettings
from shvis.mesh import generate as G

#: Actions, each drawn with equal probability.
ACTIONS = (
    "lmax",
    "exposure",
    "gamma",
    "operator",
    "mode",
    "scale",
    "ao",
    "yaw",
    "pitch",
    "drag_environment",
    "drag_object",
    "pick",
    "bake",
    "bad_file",
    "response",
    "remove_mesh",
    "bent_normals",
    "panel",
)


#: Bakes replace a mesh once the scene holds this many (memory is then measured on a
#: scene of fixed size).
MAX_MESHES = 3


@dataclass
class FuzzReport:
    """What a run saw: exceptions (action, traceback), RSS change (MB) and seconds per action."""

    seed: int
    actions: list[str] = field(default_factory=list)
    exceptions: list[tuple[str, str]] = field(default_factory=list)
    rss_mb: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    rss_delta_mb: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    seconds: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    frame_ms: list[float] = field(default_factory=list)
    error_messages: int = 0

    def summary(self) -> dict:
        """JSON-ready numbers: counts, RSS growth per action type after warm-up, times.

        Growth per type is the sum of the RSS change across that type's actions in the
        second half of the run (the first half warms caches and allocator pools up).
        """
        growth = {}
        for name, deltas in self.rss_delta_mb.items():
            half = len(deltas) // 2
            if half >= 1:
                growth[name] = float(np.sum(deltas[half:]))
        return {
            "seed": self.seed,
            "actions": len(self.actions),
            "exceptions": len(self.exceptions),
            "error_messages": self.error_messages,
            "rss_mb_start": self.rss_mb["start"][0] if self.rss_mb.get("start") else None,
            "rss_mb_end": max((v[-1] for v in self.rss_mb.values() if v), default=None),
            "rss_growth_mb_second_half_per_type": growth,
            "median_seconds_per_type": {
                k: float(np.median(v)) for k, v in self.seconds.items() if v
            },
            "frame_ms_median": float(np.median(self.frame_ms)) if self.frame_ms else None,
        }


def rss_mb() -> float:
    """Resident memory of this process (MB), from ``/proc/self/status`` (Linux)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


class _Fuzzer:
    def __init__(self, window, app, rng: random.Random, scratch: Path) -> None:
        self.win, self.app, self.rng, self.scratch = window, app, rng, scratch
        self.meshes = [G.blob(n, seed=s) for n, s in ((600, 1), (900, 2))]
        scratch.mkdir(parents=True, exist_ok=True)
        (scratch / "bad.ply").write_text("ply\nformat nonsense\n")
        (scratch / "empty.obj").write_bytes(b"")
        (scratch / "bad.exr").write_bytes(b"\x76\x2f\x31\x01garbage")
        (scratch / "bad.m").write_text("1 2\n3\n")
        k = 256
        g = 2.2 * np.log(np.arange(1, k + 1) / k)
        (scratch / "camera.m").write_text("\n".join(f"{v:.6f}" for v in g))

    def settle(self) -> None:
        for _ in range(3):
            self.app.processEvents()

    def do(self, action: str) -> None:
        getattr(self, f"a_{action}")()
        self.settle()

    # ---------------------------------------------------------------- controls
    def a_lmax(self):
        self.win.display_controls.lmax_box.setValue(
            self.rng.randint(0, self.win.display_controls.lmax_box.maximum())
        )

    def a_exposure(self):
        self.win.display_controls.exposure_box.setValue(self.rng.uniform(-6.0, 2.0))

    def a_gamma(self):
        self.win.display_controls.gamma_box.setValue(self.rng.choice([0.0, 1.0, 1.8, 2.2, 2.6]))

    def a_operator(self):
        box = self.win.display_controls.operator_box
        box.setCurrentIndex(self.rng.randrange(box.count()))

    def a_mode(self):
        box = self.win.display_controls.mode_box
        if self.rng.random() < 0.15:  # typed by hand, sometimes wrong
            box.setEditText(self.rng.choice(["band:9", "coeff:99", "nonsense", "band:0"]))
            box.lineEdit().returnPressed.emit()
            return
        index = self.rng.randrange(box.count())
        box.setCurrentIndex(index)
        box.activated.emit(index)

    def a_scale(self):
        self.win.light_controls.scale_box.setValue(self.rng.choice([0.0, 0.5, 1.0, 2.0]))

    def a_ao(self):
        self.win.light_controls.ao_box.setValue(self.rng.choice([-1.0, 0.0, 1.0, 2.0]))

    def a_yaw(self):
        self.win.light_controls.yaw.setValue(self.rng.randint(-180, 180))

    def a_pitch(self):
        self.win.light_controls.pitch.setValue(self.rng.randint(-90, 90))

    def a_bent_normals(self):
        self.win.model.set_display(bent_normals=not self.win.model.display.bent_normals)

    def a_panel(self):
        from PyQt5.QtWidgets import QDockWidget

        docks = self.win.findChildren(QDockWidget)
        dock = self.rng.choice(docks)
        dock.setVisible(not dock.isVisible())

    # ---------------------------------------------------------------- mouse
    def _drag(self, mode: str, button: str = "Left") -> None:
        inter = self.win.interaction
        inter.set_mode(mode)
        iren = inter.iren
        w, h = self.win.plotter.window_size
        x, y = w // 2 + self.rng.randint(-40, 40), h // 2 + self.rng.randint(-40, 40)
        iren.SetEventPosition(x, y)
        iren.InvokeEvent(f"{button}ButtonPressEvent")
        for _ in range(3):
            x += self.rng.randint(-30, 30)
            y += self.rng.randint(-30, 30)
            iren.SetEventPosition(x, y)
            iren.InvokeEvent("MouseMoveEvent")
        iren.InvokeEvent(f"{button}ButtonReleaseEvent")
        inter.set_mode("camera")

    def a_drag_environment(self):
        self._drag("environment")

    def a_drag_object(self):
        self._drag("object", self.rng.choice(["Left", "Middle"]))

    def a_pick(self):
        w, h = self.win.plotter.window_size
        self.win.interaction.pick(self.rng.randrange(w), self.rng.randrange(h))

    # ---------------------------------------------------------------- files and bakes
    def a_bake(self):
        settings = BakeSettings(
            lmax=self.rng.randint(0, 4),
            mode=self.rng.choice(["unshadowed", "unshadowed+ao", "shadowed"]),
            rays=16,
            scheme=self.rng.choice(["stratified", "fibonacci"]),
        )
        mesh = self.rng.choice(self.meshes)
        count = len(self.win.model.meshes)
        replace = self.rng.randrange(count) if count >= MAX_MESHES else None  # a fixed scene
        job = self.win.jobs.start_bake(mesh, f"fuzz{mesh.n_points}", settings, replace=replace)
        if self.rng.random() < 0.3:
            job.cancel()
        job.wait()
        self.settle()

    def a_bad_file(self):
        name = self.rng.choice(["bad.ply", "empty.obj", "bad.exr", "bad.m", "missing.stl"])
        path = str(self.scratch / name)
        if name.endswith(".m"):
            self.win.open_response(path)
        else:
            self.win.open_path(path)

    def a_response(self):
        if self.rng.random() < 0.5:
            self.win.open_response(str(self.scratch / "camera.m"))
        else:
            self.win.display_controls.apply(response=None)

    def a_remove_mesh(self):
        model = self.win.model
        if len(model.meshes) > 1:
            model.remove_mesh(self.rng.randrange(len(model.meshes)))


def run_fuzz(window, n_actions: int = 200, seed: int = 0, scratch: Path | None = None):
    """Drive ``window`` through ``n_actions`` random actions; returns a :class:`FuzzReport`.

    The window is put in batch mode (errors recorded, no modal dialogs) for the run.
    """
    import tempfile

    from PyQt5.QtWidgets import QApplication

    app = QApplication.instance()
    scratch = Path(scratch or tempfile.mkdtemp(prefix="shvis-fuzz-"))
    rng = random.Random(seed)
    fuzzer = _Fuzzer(window, app, rng, scratch)
    report = FuzzReport(seed)
    report.rss_mb["start"].append(rss_mb())
    batch, window.batch = window.batch, True
    errors_before = len(window.errors)
    hook = sys.excepthook  # exceptions in Qt slots and VTK observers arrive here

    def record(kind, value, tb) -> None:
        action = report.actions[-1] if report.actions else "setup"
        report.exceptions.append((action, "".join(traceback.format_exception(kind, value, tb))))

    sys.excepthook = record
    try:
        for _ in range(n_actions):
            action = rng.choice(ACTIONS)
            report.actions.append(action)
            start, before = time.perf_counter(), rss_mb()
            try:
                fuzzer.do(action)
            except Exception:  # recorded: the run goes on, the report fails the test
                report.exceptions.append((action, traceback.format_exc()))
            report.seconds[action].append(time.perf_counter() - start)
            after = rss_mb()
            report.rss_mb[action].append(after)
            report.rss_delta_mb[action].append(after - before)
            report.frame_ms.append(window.view.frame_seconds() * 1e3)
    finally:
        window.batch = batch
        sys.excepthook = hook
    report.error_messages = len(window.errors) - errors_before
    return report
