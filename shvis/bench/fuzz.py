"""A seeded random interaction of the real workbench: every control, drag, pick and bake.

:func:`run_fuzz` drives a :class:`~shvis.app.main_window.MainWindow` the way a restless
user would: every control of its menus, toolbars and docks
(:func:`~shvis.bench.fuzz_controls.discover`: Trace reference, Auto, lamps, mirrors,
undo and redo, sessions saved and opened, ...), mouse drags through VTK's interactor
events, picks, Ctrl+Z / Ctrl+Shift+Z, bakes and keyframe bakes (some cancelled at once),
meshes added and removed, bad files. File dialogs answer with files of a scratch folder
(good and bad ones, or Cancel); a modal dialog is accepted or rejected; a job still
running :data:`JOB_WAIT_S` after its action is cancelled. Per action type it records
crashes -- exceptions (raised, or left in a slot: ``sys.excepthook``) and the window's
messages that report one (:data:`CRASH`); a refused bad value is a message, not a crash --
the process' resident memory after each action and the frame time. Used by the test suite
(a short run that works every control) and by ``shvis bench app --fuzz N``.
"""

from __future__ import annotations

import fnmatch
import random
import re
import sys
import time
import traceback
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shvis.bake.settings import BakeSettings
from shvis.bench.fuzz_controls import Control, discover
from shvis.mesh import generate as G

#: Scripted actions, beside the controls :func:`~shvis.bench.fuzz_controls.discover` finds:
#: what a user does with the mouse and the keyboard, and jobs no control starts alone.
SCRIPTED = (
    "drag_environment",
    "drag_object",
    "pick",
    "bake",
    "keyframe_bake",
    "bad_file",
    "response",
    "remove_mesh",
    "bent_normals",
    "key_undo",
    "key_redo",
)


#: The scene is cut back to this many meshes after each action (memory is then measured
#: on a scene of bounded size).
MAX_MESHES = 3
#: Seconds a job (a bake, a trace, *Auto*) is waited for before it is cancelled.
JOB_WAIT_S = 3.0
#: A new entry of ``window.errors`` matching this is a crash, not a refused bad value: an
#: exception left in a slot (the window's ``Unexpected error``), a panel's redraw that raised
#: (``Panel: KeyError: ...``) or a job that raised anything but ``ValueError``/``OSError``.
CRASH = re.compile(r"^(Unexpected error: |[^:/]+: [A-Za-z_.]*(Error|Exception)\b)")


@dataclass
class FuzzReport:
    """What a run saw: crashes (action, traceback or message), RSS (MB), seconds per action."""

    seed: int
    actions: list[str] = field(default_factory=list)
    exceptions: list[tuple[str, str]] = field(default_factory=list)
    rss_mb: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    rss_delta_mb: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    rss_trace_mb: list[float] = field(default_factory=list)
    seconds: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    frame_ms: list[float] = field(default_factory=list)
    error_messages: int = 0
    #: Every action type the run could draw (scripted and discovered controls).
    action_types: list[str] = field(default_factory=list)

    def exceptions_per_type(self) -> dict[str, int]:
        """How many crashes each action type caused (types without any left out)."""
        counts: dict[str, int] = defaultdict(int)
        for action, _ in self.exceptions:
            counts[action] += 1
        return dict(counts)

    def rss_trend_mb_per_1000(self) -> float | None:
        """Least-squares slope of RSS over the second half of the run, MB per 1000 actions.

        The first half warms caches and allocator pools up; near 0 is flat memory.
        """
        rss = np.asarray(self.rss_trace_mb[len(self.rss_trace_mb) // 2 :])
        if len(rss) < 3:
            return None
        slope = np.polyfit(np.arange(len(rss), dtype=float), rss, 1)[0]
        return float(slope * 1000.0)

    def summary(self) -> dict:
        """JSON-ready numbers: counts, crashes and RSS growth per action type, times.

        Growth per type is the sum of the RSS change across that type's actions in the
        second half of the run.
        """
        growth = {}
        for name, deltas in self.rss_delta_mb.items():
            half = len(deltas) // 2
            if half >= 1:
                growth[name] = float(np.sum(deltas[half:]))
        counts: dict[str, int] = defaultdict(int)
        for action in self.actions:
            counts[action] += 1
        return {
            "seed": self.seed,
            "actions": len(self.actions),
            "action_types": len(self.action_types),
            "action_types_never_drawn": [t for t in self.action_types if t not in counts],
            "count_per_type": dict(counts),
            "exceptions": len(self.exceptions),
            "exceptions_per_type": self.exceptions_per_type(),
            "error_messages": self.error_messages,
            "rss_mb_start": self.rss_mb["start"][0] if self.rss_mb.get("start") else None,
            "rss_mb_end": self.rss_trace_mb[-1] if self.rss_trace_mb else None,
            "rss_mb_max": max(self.rss_trace_mb) if self.rss_trace_mb else None,
            "rss_trend_mb_per_1000_actions_second_half": self.rss_trend_mb_per_1000(),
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
    def __init__(self, window, app, rng: random.Random, scratch: Path, job_wait_s: float):
        self.win, self.app, self.rng, self.scratch = window, app, rng, scratch
        self.job_wait_s = job_wait_s
        self.meshes = [G.blob(n, seed=s) for n, s in ((600, 1), (900, 2))]
        scratch.mkdir(parents=True, exist_ok=True)
        (scratch / "bad.ply").write_text("ply\nformat nonsense\n")
        (scratch / "empty.obj").write_bytes(b"")
        (scratch / "bad.exr").write_bytes(b"\x76\x2f\x31\x01garbage")
        (scratch / "bad.m").write_text("1 2\n3\n")
        (scratch / "bad.shvis.json").write_text('{"version": 1, "meshes": [{"file": 3}]}')
        k = 256
        g = 2.2 * np.log(np.arange(1, k + 1) / k)
        (scratch / "camera.m").write_text("\n".join(f"{v:.6f}" for v in g))
        G.blob(700, seed=3).save(str(scratch / "blob.ply"))
        from shvis.lighting import synthetic as S

        S.sun_sky().to_environment(32).save(scratch / "sky.exr")
        self.controls: dict[str, Control] = {c.name: c for c in discover(window)}

    def action_types(self) -> list[str]:
        return [*SCRIPTED, *self.controls]

    def settle(self) -> None:
        for _ in range(3):
            self.app.processEvents()

    def do(self, action: str) -> None:
        if action in self.controls:
            self.controls[action].work(self.rng)
        else:
            getattr(self, f"a_{action}")()
        self.settle()
        self.finish_jobs()
        self.bound_scene()
        for panel in self.win.panels.values():  # a redraw's failure is this action's
            if panel.isVisible():
                panel.flush()

    def finish_jobs(self) -> None:
        """Wait up to :attr:`job_wait_s` for the jobs started, then cancel those left."""
        jobs = self.win.jobs
        deadline = time.perf_counter() + self.job_wait_s
        while jobs.running and time.perf_counter() < deadline:
            self.app.processEvents()
            time.sleep(0.005)
        while jobs.running:  # a job that ends starts another (Auto's plan, then its bake)
            for job in list(jobs.running):
                job.cancel()
                job.wait()
            self.settle()

    def bound_scene(self) -> None:
        model = self.win.model
        while len(model.meshes) > MAX_MESHES:
            model.remove_mesh(0)
        self.settle()

    # ---------------------------------------------------------------- scripted
    def a_bent_normals(self):
        self.win.model.set_display(bent_normals=not self.win.model.display.bent_normals)

    def a_key_undo(self):
        from PyQt5.QtCore import Qt
        from PyQt5.QtTest import QTest

        QTest.keyClick(self.win, Qt.Key_Z, Qt.ControlModifier)

    def a_key_redo(self):
        from PyQt5.QtCore import Qt
        from PyQt5.QtTest import QTest

        QTest.keyClick(self.win, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)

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

    def a_keyframe_bake(self):
        from shvis.bake.keyframes import hinged_box

        box, hinge = hinged_box(resolution=6)
        settings = BakeSettings(lmax=self.rng.randint(1, 3), rays=16)
        job = self.win.jobs.start_keyframe_bake(
            box, 1, hinge, (0.0, 45.0, 90.0), settings, "fuzz lid", self.rng.uniform(0, 90)
        )
        if self.rng.random() < 0.2:
            job.cancel()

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

    # ---------------------------------------------------------------- dialogs
    def file_dialog_answer(self, directory: str, filters: str, save: bool) -> str:
        """What a file dialog answers: a scratch file its filter takes, or "" (Cancel)."""
        if self.rng.random() < 0.1:
            return ""
        if save:
            return str(self.scratch / (Path(directory).name or "saved"))
        patterns = re.findall(r"\*[\w.]*", filters)
        files = sorted(
            p.name
            for p in self.scratch.iterdir()
            if any(fnmatch.fnmatch(p.name, pat) for pat in patterns)
        )
        return str(self.scratch / self.rng.choice(files)) if files else ""


def run_fuzz(
    window,
    n_actions: int = 200,
    seed: int = 0,
    scratch: Path | None = None,
    cover_all: bool = False,
    job_wait_s: float = JOB_WAIT_S,
    actions: list[str] | None = None,
) -> FuzzReport:
    """Drive ``window`` through ``n_actions`` random actions; returns a :class:`FuzzReport`.

    With ``cover_all`` the run starts with every action type once, in a seeded order
    (``n_actions`` is then at least their number); ``actions`` names the actions to run
    instead of drawing them (to replay what a run found). The window is put in batch mode (errors
    recorded, no modal error dialogs) and its file dialogs answer from ``scratch`` for the run.
    """
    import tempfile

    from PyQt5.QtCore import QTimer
    from PyQt5.QtWidgets import QApplication, QDialog, QFileDialog

    app = QApplication.instance()
    scratch = Path(scratch or tempfile.mkdtemp(prefix="shvis-fuzz-"))
    rng = random.Random(seed)
    fuzzer = _Fuzzer(window, app, rng, scratch, job_wait_s)
    report = FuzzReport(seed, action_types=fuzzer.action_types())
    if actions is not None:
        unknown = [a for a in actions if a not in report.action_types]
        if unknown:
            raise ValueError(f"no such fuzz action(s): {', '.join(unknown)}")
        n_actions = 0
    plan = list(actions or [])
    if cover_all:
        plan = list(report.action_types)
        rng.shuffle(plan)
        n_actions = max(n_actions, len(plan))
    plan += [rng.choice(report.action_types) for _ in range(max(0, n_actions - len(plan)))]
    report.rss_mb["start"].append(rss_mb())
    batch, window.batch = window.batch, True
    errors_before = len(window.errors)
    hook = sys.excepthook  # exceptions in Qt slots and VTK observers arrive here
    dialogs = {name: QFileDialog.__dict__[name] for name in ("getOpenFileName", "getSaveFileName")}
    QFileDialog.getOpenFileName = staticmethod(
        lambda parent, caption="", directory="", filter="", *a, **k: (
            fuzzer.file_dialog_answer(directory, filter, save=False),
            "",
        )
    )
    QFileDialog.getSaveFileName = staticmethod(
        lambda parent, caption="", directory="", filter="", *a, **k: (
            fuzzer.file_dialog_answer(directory, filter, save=True),
            "",
        )
    )
    answers = random.Random(seed + 1)  # its own draws: the timer's ticks vary from run to run

    def answer_modal() -> None:
        dialog = QApplication.activeModalWidget()
        if isinstance(dialog, QDialog):
            dialog.accept() if answers.random() < 0.5 else dialog.reject()

    closer = QTimer()
    closer.timeout.connect(answer_modal)
    closer.start(20)

    def record(kind, value, tb) -> None:
        action = report.actions[-1] if report.actions else "setup"
        report.exceptions.append((action, "".join(traceback.format_exception(kind, value, tb))))

    sys.excepthook = record
    try:
        for action in plan:
            report.actions.append(action)
            start, before = time.perf_counter(), rss_mb()
            seen = len(window.errors)
            try:
                fuzzer.do(action)
            except Exception:  # recorded: the run goes on, the report fails the test
                report.exceptions.append((action, traceback.format_exc()))
            for message in window.errors[seen:]:
                if CRASH.match(message):
                    report.exceptions.append((action, message))
            report.seconds[action].append(time.perf_counter() - start)
            after = rss_mb()
            report.rss_mb[action].append(after)
            report.rss_delta_mb[action].append(after - before)
            report.rss_trace_mb.append(after)
            report.frame_ms.append(window.view.frame_seconds() * 1e3)
    finally:
        closer.stop()
        for name, original in dialogs.items():
            setattr(QFileDialog, name, original)
        window.batch = batch
        sys.excepthook = hook
    report.error_messages = len(window.errors) - errors_before
    return report
