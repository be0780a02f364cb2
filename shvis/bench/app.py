"""``shvis bench app``: interaction frame time of the workbench vs a bare Qt plotter.

Rotating the environment at lmax 4 (light rotation + uniform upload + render of the
whole window's 3-D view) for the demo scene and a 200k-vertex mesh, next to a bare
``pyvistaqt.QtInteractor`` drawing the same mesh with plain shading, in the same run.
Needs an X display; without one the suite re-runs itself under ``xvfb-run``.
Then the frame gaps of a camera drag (one azimuth step and a render per frame, as fast as
the event loop allows) while a 200k-vertex mesh bakes in the background with the GUI's
settings, against the same drag with nothing baking.
Writes ``app.json``, ``app_frame_time.png`` and ``app_frame_gaps.png``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from shvis.bench.common import new_figure, save_figure, write_json
from shvis.shading.display import DisplayState

STEPS = 12


def _measure(quick: bool) -> dict:
    os.environ.setdefault("QT_API", "pyqt5")
    from PyQt5 import sip
    from PyQt5.QtCore import QSettings
    from PyQt5.QtWidgets import QApplication
    from pyvistaqt import QtInteractor

    from shvis.app.main_window import MainWindow
    from shvis.app.model import MeshEntry, SceneModel
    from shvis.bake import bake
    from shvis.lighting import synthetic as S
    from shvis.mesh import generate as G

    sip.setdestroyonexit(False)
    app = QApplication.instance() or QApplication([])
    scenes = {"demo": G.demo_scene(), "blob_200k": G.blob(50_000 if quick else 200_000)}
    env = S.sun_sky().to_environment(512)
    out = {}
    for name, mesh in scenes.items():
        baked = bake(mesh, 4, "unshadowed")
        model = SceneModel(display=DisplayState(lmax=4))
        model.set_environment(env)
        settings = QSettings(
            str(Path(os.environ.get("TMPDIR", "/tmp")) / "shvis-bench.ini"), QSettings.IniFormat
        )
        win = MainWindow(model, settings=settings)
        win.resize(1500, 950)
        win.show()
        model.add_mesh(MeshEntry(name, baked))
        app.processEvents()
        times = []
        for step in range(STEPS):
            start = time.perf_counter()
            model.set_env_angles(5.0 * (step + 1), 0.0, 0.0)  # uploads and renders once
            win.plotter.ren_win.WaitForCompletion()
            times.append(time.perf_counter() - start)
            app.processEvents()
        size = win.plotter.interactor.size()
        win.hide()
        bare = QtInteractor()
        bare.resize(size)
        bare.show()
        bare.add_mesh(mesh, color="white", smooth_shading=True)
        bare.view_isometric()
        app.processEvents()
        bare_times = []
        for _ in range(STEPS):
            start = time.perf_counter()
            bare.camera.Azimuth(5.0)
            bare.ren_win.Render()
            bare.ren_win.WaitForCompletion()
            bare_times.append(time.perf_counter() - start)
            app.processEvents()
        bare.hide()
        out[name] = {
            "vertices": mesh.n_points,
            "view_size": [size.width(), size.height()],
            "env_rotation_frame_s": float(np.median(times)),
            "bare_frame_s": float(np.median(bare_times)),
        }
        out[name]["ratio"] = out[name]["env_rotation_frame_s"] / out[name]["bare_frame_s"]
    return out


#: Frames of the drag measured without a bake (the baseline of the gap chart).
IDLE_FRAMES = 60


def _drag_gaps(app, win, keep_going) -> list[float]:
    """Seconds between the ends of consecutive drag frames while ``keep_going()``."""
    stamps = [time.perf_counter()]
    while keep_going():
        win.plotter.camera.Azimuth(2.0)
        win.plotter.render()
        win.plotter.ren_win.WaitForCompletion()
        app.processEvents()
        stamps.append(time.perf_counter())
    return np.diff(stamps).tolist()


def _frame_gaps(quick: bool) -> dict:
    """Drag frame gaps with and without a background bake of a 200k mesh (50k quick)."""
    os.environ.setdefault("QT_API", "pyqt5")
    from PyQt5 import sip
    from PyQt5.QtCore import QSettings
    from PyQt5.QtWidgets import QApplication

    from shvis.app.bake_job import gui_bake_threads
    from shvis.app.main_window import MainWindow
    from shvis.app.model import MeshEntry, SceneModel
    from shvis.bake import bake
    from shvis.lighting import synthetic as S
    from shvis.mesh import generate as G
    from shvis.mesh import prepare_mesh

    sip.setdestroyonexit(False)
    app = QApplication.instance() or QApplication([])
    settings = QSettings(
        str(Path(os.environ.get("TMPDIR", "/tmp")) / "shvis-gaps.ini"), QSettings.IniFormat
    )
    win = MainWindow(SceneModel(display=DisplayState(lmax=4)), settings=settings, batch=True)
    win.resize(1500, 950)
    win.show()
    win.model.set_environment(S.sun_sky().to_environment(512))
    win.model.add_mesh(MeshEntry("demo", bake(G.demo_scene(), 4, "unshadowed")))
    app.processEvents()
    count = iter(range(IDLE_FRAMES))
    idle = _drag_gaps(app, win, lambda: next(count, None) is not None)
    big = prepare_mesh(G.blob(50_000 if quick else 200_000, seed=4), "blob")
    settings_used = win.jobs.default_bake()
    start = time.perf_counter()
    job = win.jobs.start_bake(big, "gaps", settings_used)
    while not job.isRunning() and not job.isFinished():
        app.processEvents()
    busy = _drag_gaps(app, win, job.isRunning)
    bake_s = time.perf_counter() - start
    job.wait()
    win.hide()

    def stats(gaps: list[float]) -> dict:
        g = np.asarray(gaps) * 1e3
        return {
            "frames": len(g),
            "median_ms": float(np.median(g)),
            "p99_ms": float(np.percentile(g, 99)),
            "max_ms": float(g.max()),
        }

    return {
        "vertices": big.n_points,
        "bake": {
            "lmax": settings_used.lmax,
            "rays": settings_used.rays,
            "scheme": settings_used.scheme,
            "threads": gui_bake_threads(),
            "cores": os.cpu_count(),
            "seconds": bake_s,
        },
        "idle": stats(idle),
        "during_bake": stats(busy),
        "gaps_during_bake_ms": [round(1e3 * g, 2) for g in busy],
    }


def _under_xvfb(call: str) -> dict:
    """Run ``shvis.bench.app.<call>`` in a child under ``xvfb-run``; its RESULT JSON."""
    code = (
        f"import json, sys; from shvis.bench import app; print('RESULT' + json.dumps(app.{call}))"
    )
    res = subprocess.run(
        [
            "xvfb-run",
            "-a",
            "-s",
            "-screen 0 1920x1200x24",
            sys.executable,
            "-W",
            "ignore",
            "-c",
            code,
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    line = [x for x in res.stdout.splitlines() if x.startswith("RESULT")][-1]
    return json.loads(line[len("RESULT") :])


def _fuzz(n_actions: int, seed: int = 0) -> dict:
    """The seeded random-interaction run on the demo blob; :meth:`FuzzReport.summary`."""
    os.environ.setdefault("QT_API", "pyqt5")
    from PyQt5 import sip
    from PyQt5.QtCore import QSettings
    from PyQt5.QtWidgets import QApplication

    from shvis.app.main_window import MainWindow
    from shvis.app.model import MeshEntry, SceneModel
    from shvis.bake import bake
    from shvis.bench.fuzz import run_fuzz
    from shvis.lighting import synthetic as S
    from shvis.mesh import generate as G

    sip.setdestroyonexit(False)
    app = QApplication.instance() or QApplication([])
    settings = QSettings(
        str(Path(os.environ.get("TMPDIR", "/tmp")) / "shvis-fuzz.ini"), QSettings.IniFormat
    )
    win = MainWindow(SceneModel(), settings=settings)
    win.resize(1200, 800)
    win.show()
    win.model.set_environment(S.sun_sky().to_environment(256))
    win.model.add_mesh(MeshEntry("blob", bake(G.blob(3000, seed=1), 4, "shadowed", 32)))
    app.processEvents()
    report = run_fuzz(win, n_actions, seed=seed)
    summary = report.summary()
    summary["exception_list"] = [
        {"action": action, "traceback": text} for action, text in report.exceptions
    ]
    return summary


def run_fuzz_suite(out_dir: Path, n_actions: int) -> list[Path]:
    """``shvis bench app --fuzz N``: exceptions, RSS per action type, frame times."""
    out_dir = Path(out_dir)
    call = f"_fuzz({int(n_actions)})"
    data = _under_xvfb(call) if not os.environ.get("DISPLAY") else _fuzz(int(n_actions))
    return [write_json(out_dir / "app_fuzz.json", data)]


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite (under Xvfb when there is no display); returns the files written."""
    out_dir = Path(out_dir)
    if not os.environ.get("DISPLAY"):
        results = _under_xvfb(f"_measure({quick})")
        gaps = _under_xvfb(f"_frame_gaps({quick})")
    else:
        results = _measure(quick)
        gaps = _frame_gaps(quick)
    data = {
        "steps": STEPS,
        "lmax": 4,
        "scenes": results,
        "quick": quick,
        "summary": {k: v["ratio"] for k, v in results.items()},
        "frame_gaps": gaps,
    }
    fig, (ax,) = new_figure()
    names = list(results)
    x = np.arange(len(names))
    ax.bar(
        x - 0.2,
        [results[n]["env_rotation_frame_s"] * 1e3 for n in names],
        0.4,
        label="workbench, rotating the environment (lmax 4)",
    )
    ax.bar(
        x + 0.2,
        [results[n]["bare_frame_s"] * 1e3 for n in names],
        0.4,
        label="bare QtInteractor, plain shading",
    )
    ax.set_xticks(x, [f"{n}\n{results[n]['vertices']:,} vtx" for n in names])
    ax.set(ylabel="ms per frame", title="interaction frame time (Xvfb + llvmpipe)")
    ax.legend(fontsize=8)
    written = [
        write_json(out_dir / "app.json", data),
        save_figure(fig, out_dir / "app_frame_time.png"),
    ]
    fig, (ax,) = new_figure()
    during = gaps["gaps_during_bake_ms"]
    ax.plot(np.arange(len(during)), during, lw=0.8, label="drag frames during the bake")
    ax.axhline(gaps["idle"]["max_ms"], color="k", ls=":", label="longest gap, nothing baking")
    ax.axhline(100.0, color="r", ls="--", label="100 ms")
    bake = gaps["bake"]
    ax.set(
        xlabel="frame",
        ylabel="ms since the previous frame",
        title=(
            f"camera drag while {gaps['vertices']:,} vertices bake "
            f"(lmax {bake['lmax']}, {bake['rays']} rays, {bake['threads']} of "
            f"{bake['cores']} cores)"
        ),
    )
    ax.legend(fontsize=8)
    written.append(save_figure(fig, out_dir / "app_frame_gaps.png"))
    return written
