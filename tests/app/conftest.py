"""Fixtures for the workbench tests: real Qt under Xvfb (pytest-xvfb), real VTK."""

import os

import numpy as np
import pytest
from PyQt5.QtCore import QSettings

from shvis.app.lamp_panel import START
from shvis.app.main_window import MainWindow
from shvis.app.model import MeshEntry, SceneModel
from shvis.bake import bake
from shvis.lighting import synthetic as S
from shvis.mesh import generate as G
from shvis.shading.display import DisplayState


@pytest.fixture(scope="session", autouse=True)
def llvmpipe_rasterises_in_the_calling_thread():
    """``LP_NUM_THREADS=0`` for Qt's GLX contexts: no llvmpipe rasterizer threads.

    A suite run hung for good inside a QOpenGLWidget's compose: llvmpipe's rasterizer thread
    stuck in glibc's ``pthread_cond_broadcast`` (``__condvar_quiesce_and_switch_g1``, seen
    with gdb; glibc 2.36), the main thread waiting on its fence. Mesa reads the variable
    when it makes a screen: the GLX one comes with the first window, after this runs; the
    EGL screen of the offscreen tests before keeps its threads.
    """
    os.environ["LP_NUM_THREADS"] = "0"


@pytest.fixture(scope="session")
def small_baked():
    return bake(G.blob(3000, seed=1), 4, "shadowed", 32)


@pytest.fixture(scope="session")
def workbench(qapp, tmp_path_factory):
    """One window for the whole session, never deleted.

    Deleting a window with pyvistaqt's QOpenGLWidgets crashed a *later* test inside
    pyvistaqt's context-destroyed handler (pyvistaqt 0.14.1); sip is told not to destroy
    C++ objects at exit, so the window is simply leaked when the tests end.
    """
    from PyQt5 import sip

    sip.setdestroyonexit(False)
    root = tmp_path_factory.mktemp("workbench")
    settings = QSettings(str(root / "settings.ini"), QSettings.IniFormat)
    win = MainWindow(SceneModel(display=DisplayState(lmax=4)), settings=settings)
    win.resize(1200, 800)
    win.show()
    yield win
    win.jobs.stop()
    win.hide()


@pytest.fixture
def window(workbench, qtbot, tmp_path, monkeypatch, small_baked):
    """The session window reset to a known scene: the sun sky and one small blob."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    win = workbench
    model = win.model
    model.set_lamps(())  # through the model: the view takes the lamps' actors away
    model.set_neighbours(False)
    model.meshes.clear()
    model.selected = None
    model.highlighted = False
    model.env_angles = (0.0, 0.0, 0.0)
    model.max_lights = 0
    model.auto_lights = False  # the tests choose their lights (test_default_lights: auto)
    win.neighbours_action.setChecked(False)
    for name, value in (*zip("xyz", START, strict=True), ("radius", 0.25), ("radiance", 200.0)):
        box = win.lamp_panel.boxes[name]  # what an earlier test (the fuzz) typed is gone
        box.blockSignals(True)
        box.setValue(value)
        box.blockSignals(False)
    win.lamp_panel.entries = []
    win.lamp_panel.show_model()  # the dock empty and off
    model.display = DisplayState(exposure=-3.0)
    model.auto_exposure = False  # the tests' pictures are made at a fixed -3 EV
    model.set_environment(S.sun_sky().to_environment(256))
    model.add_mesh(MeshEntry("blob", small_baked))  # diffuse: materials start empty
    qtbot.waitExposed(win)
    yield win


@pytest.fixture
def errors(monkeypatch):
    """Record error dialogs instead of blocking on them (the dialog call is Qt's own)."""
    from PyQt5.QtWidgets import QMessageBox

    seen = []
    monkeypatch.setattr(
        QMessageBox, "critical", lambda parent, title, text: seen.append((title, text))
    )
    return seen


def grab_array(widget):
    image = widget.grab().toImage().convertToFormat(4)  # Format_RGB32
    w, h = image.width(), image.height()
    ptr = image.bits()
    ptr.setsize(h * w * 4)
    bgra = np.frombuffer(ptr, np.uint8).reshape(h, w, 4)  # Format_RGB32: B, G, R, A bytes
    return bgra[..., 2::-1].copy()
