"""What is typed into the workbench's number boxes is taken as typed, or refused with the range.

Typed with real key events (QTest): Qt's own boxes turned lmax 99 into 9, rays 0 into 256
and a lamp's x -1.2 into -1.00 without a word.
"""

import math

import pytest
from PyQt5.QtCore import Qt

from shvis.app.dialogs import BakeSettingsDialog
from shvis.bake.settings import BakeSettings


def type_into(qtbot, box, text):
    """Select the box's text, type ``text`` and press Enter, as a user does."""
    box.lineEdit().selectAll()
    qtbot.keyClicks(box, text)
    qtbot.keyClick(box, Qt.Key_Return)


@pytest.fixture
def dialog(qtbot):
    d = BakeSettingsDialog(BakeSettings(lmax=4, mode="shadowed", rays=256), n_vertices=3000)
    qtbot.addWidget(d)
    d.show()
    return d


def test_bake_dialog_takes_lmax_99_as_typed(dialog, qtbot):
    type_into(qtbot, dialog.lmax, "99")  # Enter: the dialog's OK
    assert dialog.result() == BakeSettingsDialog.Accepted
    assert dialog.settings().lmax == 99  # 3000 x 100^2 floats and 256 x 100^2 madds fit


def test_bake_dialog_refuses_0_rays_and_an_lmax_too_big_for_the_rays(dialog, qtbot):
    type_into(qtbot, dialog.rays, "0")
    assert dialog.isVisible() and dialog.result() != BakeSettingsDialog.Accepted
    assert "rays per vertex must be in [1, 1048576], got 0" in dialog.problem.text()
    assert dialog.rays.value() == 256  # the last value, shown with the reason
    type_into(qtbot, dialog.lmax, "200")  # 256 rays x 201^2 SH madds: over the 2^22 limit
    assert dialog.isVisible() and dialog.result() != BakeSettingsDialog.Accepted
    assert f"lmax <= {math.isqrt(2**22 // 256) - 1} at 256 rays" in dialog.problem.text()


def test_lamp_x_keeps_its_decimals_and_out_of_range_is_said(window, qtbot, errors):
    window.lamp_panel.add_lamp()
    x = window.lamp_panel.boxes["x"]
    type_into(qtbot, x, "-1.2")
    assert x.text() == "-1.2"
    assert window.model.lamps[0].position[0] == pytest.approx(-1.2, abs=1e-12)
    type_into(qtbot, x, "-1.234")
    assert window.model.lamps[0].position[0] == pytest.approx(-1.234, abs=1e-12)
    type_into(qtbot, x, "300000000")
    qtbot.waitUntil(lambda: bool(errors), timeout=5000)
    assert errors == [("Lamp", "lamp x must be in [-100000000, 100000000], got 300000000")]
    assert window.model.lamps[0].position[0] == pytest.approx(-1.234, abs=1e-12)


def test_display_lmax_beyond_the_bake_is_refused_with_its_range(window, qtbot, errors):
    box = window.display_controls.lmax_box
    type_into(qtbot, box, "9")  # the blob is baked at lmax 4
    qtbot.waitUntil(lambda: bool(errors), timeout=5000)
    assert errors == [("Display", "lmax must be in [0, 4], got 9")]
    assert window.model.lmax == 4 and box.value() == 4
