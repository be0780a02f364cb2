"""The workbench on a 1280 x 720 screen (its own Xvfb): it fits, and so does every control."""

import json
import shutil
import subprocess
import sys

import pytest

CHECK = """
import json, os, sys
os.environ.setdefault("QT_API", "pyqt5")
from PyQt5.QtCore import QRect, QSettings
from PyQt5.QtWidgets import QApplication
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
view = win.plotter.interactor
print(json.dumps({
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
