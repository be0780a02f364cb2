"""Every toolbar control and dock button says what it does; modes have unique shortcuts."""

from collections import Counter

from PyQt5.QtCore import Qt
from PyQt5.QtWidgets import (
    QAbstractButton,
    QAbstractSpinBox,
    QAction,
    QComboBox,
    QDockWidget,
    QSlider,
    QToolBar,
    QToolButton,
    QWidgetAction,
)

from shvis.shading.display import PLAIN_MODES

CONTROLS = (QAbstractButton, QAbstractSpinBox, QComboBox, QSlider)


def untold(window):
    """Toolbar controls and dock buttons without a tooltip that says more than their text."""
    out = []
    for bar in window.findChildren(QToolBar):
        for action in bar.actions():
            widget = bar.widgetForAction(action)
            if action.isSeparator():
                continue
            if isinstance(action, QWidgetAction) and not isinstance(widget, QToolButton):
                ws = [widget] if isinstance(widget, CONTROLS) else widget.findChildren(CONTROLS)
                out += [f"{bar.windowTitle()}: {type(w).__name__}" for w in ws if not w.toolTip()]
            elif action.toolTip().strip() in ("", action.text().replace("&", "").strip(".")):
                out.append(f"{bar.windowTitle()}: {action.text()}")  # Qt's default: the text
    for dock in window.findChildren(QDockWidget):
        out += [
            f"{dock.windowTitle()}: {b.text()}"
            for b in dock.widget().findChildren(QAbstractButton)
            if not b.toolTip()
        ]
    return out


def test_every_toolbar_control_and_dock_button_has_a_tooltip(window):
    assert untold(window) == []


def test_shortcuts_are_unique_and_switch_mouse_and_display_modes(window, qtbot):
    keys = [a.shortcut().toString() for a in window.findChildren(QAction) if a.shortcut()]
    assert [k for k, n in Counter(keys).items() if n > 1] == []
    assert len(window.display_mode_actions) == len(PLAIN_MODES)
    window.activateWindow()
    qtbot.waitUntil(window.isActiveWindow, timeout=5000)
    window.plotter.interactor.setFocus()  # where the user's keys go: the 3-D view
    qtbot.keyClick(window.plotter.interactor, Qt.Key_O, Qt.AltModifier)
    assert window.interaction.mode == "object" and window.mode_actions["object"].isChecked()
    qtbot.keyClick(window.plotter.interactor, Qt.Key_C, Qt.AltModifier)
    assert window.interaction.mode == "camera"
    qtbot.keyClick(window.plotter.interactor, Qt.Key_4, Qt.AltModifier)
    assert window.model.display.mode == PLAIN_MODES[3] == "ao"
    assert window.display_controls.mode_box.currentText() == "ao"
    qtbot.keyClick(window.plotter.interactor, Qt.Key_1, Qt.AltModifier)
    assert window.model.display.mode == "sh_ao"
