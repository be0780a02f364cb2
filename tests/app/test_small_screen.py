"""The workbench on a 1280 x 720 screen (its own Xvfb): it fits, so does every control, and
every dock panel, brought to the front, has room for its plot."""

import json
import shutil
import subprocess
import sys

import pytest

CHECK = """
import json, os, sys
os.environ.setdefault("QT_API", "pyqt5")
from PyQt5.QtCore import QRect, QSettings
from PyQt5.QtWidgets import QApplication, QDockWidget
app = QApplication(sys.argv[:1])
from shvis.app.main_window import MainWindow
from shvis.app.model import SceneModel
win = MainWindow(SceneModel(), settings=QSettings(sys.argv[1], QSettings.IniFormat))
win.show()
for _ in range(20):
    app.processEvents()
free = app.primaryScreen().availableGeometry()
frame = win.frameGeometry()
hidden = []
for w in (*win.light_controls.controls, *win.display_controls.controls):
    box = QRect(w.mapTo(win, w.rect().topLeft()), w.size())
    if not (w.isVisible() and win.rect().contains(box)):
        hidden.append(type(w).__name__)
plots = {}  # each dock brought to the front: its drawing's height (px)
for dock in win.findChildren(QDockWidget):
    dock.raise_()
    for _ in range(10):
        app.processEvents()
    panel = dock.widget()
    drawing = getattr(panel, "canvas", None) or getattr(getattr(panel, "plotter", None),
                                                        "interactor", None)
    plots[dock.windowTitle()] = (drawing or panel).height() if dock.isVisible() else 0
view = win.plotter.interactor
print(json.dumps({
    "plots": plots,
    "screen": [free.width(), free.height()],
    "window": [frame.width(), frame.height()],
    "view": [view.width(), view.height()],
    "hidden": hidden,
}))
win.close()
"""


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run")
def test_every_toolbar_control_is_visible_at_1280x720(tmp_path):
    script = tmp_path / "check.py"
    script.write_text(CHECK)
    res = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", sys.executable, str(script),
         str(tmp_path / "settings.ini")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert got["screen"] == [1280, 720]
    assert got["window"][0] <= 1280 and got["window"][1] <= 720
    assert got["hidden"] == [], got
    assert got["view"][0] >= 0.4 * 1280 and got["view"][1] >= 0.4 * 720  # room to look
    assert len(got["plots"]) == 10  # seven panels, the meshes, the log and the lamps
    assert {title: h for title, h in got["plots"].items() if h < 150} == {}, got["plots"]
