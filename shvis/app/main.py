"""Starting the workbench: ``shvis view`` and ``shvis demo``.

Without a display (no ``$DISPLAY``) the command re-runs itself under ``xvfb-run`` and,
for the demo, saves a screenshot of the whole window -- so the main job runs anywhere.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

DEMO_SCREENSHOT = Path("out") / "demo" / "workbench.png"
#: The demo bake: enough bands for a visible sun shadow, enough rays for a quiet ground.
DEMO_BAKE = {"lmax": 6, "mode": "shadowed", "rays": 256, "scheme": "fibonacci"}
#: The keyframe demo: a box whose lid swings 0-120 degrees, a keyframe every 10 degrees
#: (``shvis bench keyframes``: 10 degrees keeps mid-angle errors to a few per cent).
LID_ANGLES = tuple(range(0, 121, 10))
LID_BAKE = {"lmax": 4, "mode": "shadowed", "rays": 128, "scheme": "fibonacci"}
LID_POSE = 55.0
#: The dynamic demo (thesis part II): the demo scene, a chrome ball beside it that lights
#: it and is lit by it (its cube map), and a near lamp -- drag either in *Move object*.
BALL_RADIUS = 0.45
BALL_AT = (1.75, -0.55, 0.75)
BALL_BAKE = {"lmax": 6, "mode": "unshadowed", "rays": 256, "scheme": "fibonacci"}
CHROME_F0 = 0.9
DYNAMIC_LAMP = ((-1.4, 1.3, 1.4), 0.15, 400.0)


def needs_virtual_display() -> bool:
    """No X display and no Qt platform chosen: Qt's xcb plugin would fail."""
    return not os.environ.get("DISPLAY") and not os.environ.get("QT_QPA_PLATFORM")


def rerun_under_xvfb(argv: list[str]) -> int:
    """Run ``python -m shvis.cli argv`` under ``xvfb-run``; returns its exit status."""
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        print(
            "no display and no xvfb-run: install it (apt-get install xvfb xauth) or set DISPLAY",
            file=sys.stderr,
        )
        return 2
    cmd = [xvfb, "-a", "-s", "-screen 0 1920x1200x24", sys.executable, "-m", "shvis.cli", *argv]
    return subprocess.call(cmd)


def run_workbench(
    meshes: list[str],
    env: str | None,
    screenshot: Path | None,
    demo: bool = False,
    response: str | None = None,
    import_options: dict | None = None,
    lid: bool = False,
    dynamic: bool = False,
    session: str | None = None,
) -> int:
    """Open the window; with ``screenshot``, save it once everything is baked and exit.

    Exit status 2 when something could not be opened or baked (then no screenshot is
    written: the message is on stderr).

    ``lid``: the keyframe demo (a box with a hinged lid, posed by the *pose* slider);
    ``dynamic``: the demo scene with a chrome ball and a lamp, lighting each other;
    ``response``: an HDR Shop camera response curve (``.m``) to tonemap with;
    ``import_options``: ``orient`` and ``up`` for the meshes opened (see
    :mod:`shvis.mesh.orient`); ``session``: a session file (:mod:`shvis.app.session`)
    opened first, in place of ``env`` (``meshes`` join it).
    """
    os.environ.setdefault("QT_API", "pyqt5")
    from PyQt5.QtCore import QTimer
    from PyQt5.QtWidgets import QApplication

    from shvis.app.bake_job import BakeJob
    from shvis.app.main_window import MainWindow
    from shvis.app.model import SceneModel
    from shvis.lighting.report import load_environment
    from shvis.mesh.generate import demo_scene

    app = QApplication.instance() or QApplication(sys.argv[:1])
    from shvis.bake.settings import BakeSettings
    from shvis.shading.display import DisplayState

    model = SceneModel(
        display=DisplayState(lmax=DEMO_BAKE["lmax"] if demo else 4), auto_lights=session is None
    )
    import warnings

    try:
        with warnings.catch_warnings(record=True) as env_warnings:  # for the Log, below
            warnings.simplefilter("always")
            if session is None:
                model.set_environment(load_environment(env or "sky"))
    except (ValueError, OSError) as exc:
        print(f"shvis: cannot open environment: {exc}", file=sys.stderr)
        return 2
    if demo:  # the sun behind the blob, so its shadow falls towards the camera
        model.set_env_angles(160.0, 0.0, 0.0)
    settings = None
    if screenshot is not None:  # a reproducible picture: the default layout, no history
        import tempfile

        from PyQt5.QtCore import QSettings

        scratch = tempfile.mkdtemp(prefix="shvis-settings-")
        settings = QSettings(str(Path(scratch) / "workbench.ini"), QSettings.IniFormat)
    window = MainWindow(model, settings=settings, batch=screenshot is not None)
    sys.excepthook = window.unexpected_error  # PyQt5 would abort on a slot's exception
    for w in env_warnings:  # the terminal and the Log dock
        print(f"shvis: warning: {w.message}", file=sys.stderr)
        window.warn(str(w.message))
    window.set_import_options(**(import_options or {}))
    window.show()
    if session is not None and not window.open_session(session):
        window.close()
        return 2
    if response is not None and not window.open_response(response):
        window.close()
        return 2
    pending = {"n": 0}
    status = {"code": 0}

    def maybe_finish() -> None:
        pending["n"] -= 1
        if pending["n"] <= 0 and screenshot is not None:
            QTimer.singleShot(300, finish)

    def finish() -> None:
        app.processEvents()
        if window.errors or status["code"]:  # said on stderr already; no picture of it
            print(f"shvis: no screenshot written to {screenshot}", file=sys.stderr)
        else:
            path = window.save_screenshot(screenshot)
            print(f"wrote a screenshot of the workbench to {path.resolve()}")
        window.close()
        app.quit()

    window.jobs.finished.connect(maybe_finish)
    if demo:
        pending["n"] += 1
        window.jobs.start_bake(demo_scene(), "demo", BakeSettings(**DEMO_BAKE))
    if dynamic:
        from shvis.lighting.local import SphereLight
        from shvis.lighting.reflection import Material
        from shvis.mesh.generate import ball

        position, radius, radiance = DYNAMIC_LAMP
        model.set_lamps([SphereLight(position, radius, [radiance] * 3)])
        model.set_neighbours(True)
        window.neighbours_action.setChecked(True)
        pending["n"] += 1
        window.jobs.start_bake(
            ball(BALL_RADIUS),
            "chrome ball",
            BakeSettings(**BALL_BAKE),
            entry_options={"translation": BALL_AT, "materials": {0: Material(CHROME_F0)}},
        )
    if lid:
        from shvis.bake.keyframes import hinged_box

        pending["n"] += 1
        box, hinge = hinged_box()
        window.jobs.start_keyframe_bake(
            box, 1, hinge, LID_ANGLES, BakeSettings(**LID_BAKE), "hinged box", LID_POSE
        )
    for path in meshes:
        opened = window.open_mesh(path)
        if isinstance(opened, BakeJob):
            pending["n"] += 1
        elif opened is None:
            status["code"] = 2
    if screenshot is not None and pending["n"] == 0:
        QTimer.singleShot(300, finish)
    app.exec_()
    return 2 if status["code"] or window.errors else 0
