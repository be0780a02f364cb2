"""The workbench's controls, found in its menus, toolbars and docks, and how to work each.

:func:`discover` lists every control a user can reach -- each menu and toolbar
:class:`~PyQt5.QtWidgets.QAction` (the dock toggles of the View menu among them) and every
button, check box, spin box, combo box, slider and list in the toolbars and docks, and each
dock's tab (brought to the front) -- as a
:class:`Control` with a stable name (``menu:File/Save session...``,
``dock:Lamp/lamps on``, ...). A control added to the window is so fuzzed with no change
here. :meth:`Control.work` operates one the way a user would: a click, a value chosen or
typed (sometimes out of range, which the window must refuse with a message), a row picked.
Only *Quit* is left out (it closes the window).
"""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass

from PyQt5.QtCore import Qt
from PyQt5.QtTest import QTest
from PyQt5.QtWidgets import (
    QAbstractButton,
    QAbstractSlider,
    QAbstractSpinBox,
    QAction,
    QComboBox,
    QDockWidget,
    QDoubleSpinBox,
    QListWidget,
    QMenu,
    QScrollBar,
    QToolBar,
    QToolButton,
    QWidget,
    QWidgetAction,
)

#: Menu entries never fuzzed (menu text without ``&``).
LEFT_OUT = frozenset({"File/Quit"})
#: Menus whose entries change while the window runs: one control picks any entry.
DYNAMIC_MENUS = frozenset({"File/Recent files"})
#: Texts typed into editable combo boxes: valid, out of range and nonsense.
TYPED_MODES = ("band:9", "coeff:99", "nonsense", "band:0", "")


@dataclass(frozen=True)
class Control:
    """One control: its name, what kind of control it is, and the Qt object."""

    name: str
    kind: str  # action, menu, button, spin, combo, slider, list, tab
    target: QAction | QMenu | QWidget

    def work(self, rng: random.Random) -> None:
        """Operate the control once as a user would (a disabled one is left alone)."""
        target = self.target
        if not target.isEnabled():
            return
        getattr(self, f"_{self.kind}")(rng)

    def _action(self, rng: random.Random) -> None:
        self.target.trigger()

    def _tab(self, rng: random.Random) -> None:
        self.target.show()
        self.target.raise_()  # its tab clicked: the dock in front of those it shares a place with

    def _menu(self, rng: random.Random) -> None:
        entries = [a for a in self.target.actions() if not a.isSeparator()]
        if entries:
            rng.choice(entries).trigger()

    def _button(self, rng: random.Random) -> None:
        self.target.click()

    def _spin(self, rng: random.Random) -> None:
        box = self.target
        low, high = box.minimum(), box.maximum()
        if rng.random() < 0.2:  # typed by hand, out of range: refused with a message
            wrong = rng.choice([high + abs(high) + 1, low - abs(low) - 1])
            box.lineEdit().setText(f"{wrong:g}")
            QTest.keyClick(box, Qt.Key_Return)
        elif isinstance(box, QDoubleSpinBox):
            box.setValue(rng.uniform(low, min(high, low + 1e3)))
        else:
            box.setValue(rng.randint(low, high))

    def _combo(self, rng: random.Random) -> None:
        box = self.target
        if box.isEditable() and rng.random() < 0.2:
            box.setEditText(rng.choice(TYPED_MODES))
            box.lineEdit().returnPressed.emit()
        elif box.count():
            index = rng.randrange(box.count())
            box.setCurrentIndex(index)
            box.activated.emit(index)

    def _slider(self, rng: random.Random) -> None:
        self.target.setValue(rng.randint(self.target.minimum(), self.target.maximum()))

    def _list(self, rng: random.Random) -> None:
        widget = self.target
        if not widget.count():
            return
        row = rng.randrange(widget.count())
        widget.setCurrentRow(row)
        item = widget.item(row)
        if item.flags() & Qt.ItemIsUserCheckable and rng.random() < 0.5:
            item.setCheckState(Qt.Unchecked if item.checkState() else Qt.Checked)


def _text(action: QAction) -> str:
    return action.text().replace("&", "")


def _widget_label(widget: QWidget) -> str:
    for label in (
        getattr(widget, "name", None),
        widget.text() if isinstance(widget, QAbstractButton) else None,
        widget.toolTip().split(":")[0][:40],
        type(widget).__name__,
    ):
        if isinstance(label, str) and label:
            return label
    return type(widget).__name__


def _menu_controls(menu: QMenu, path: str) -> list[Control]:
    found = []
    for action in menu.actions():
        if action.isSeparator() or not action.text():
            continue
        name = f"{path}/{_text(action)}"
        if action.menu() is not None:
            if name in DYNAMIC_MENUS:
                found.append(Control(f"menu:{name}/*", "menu", action.menu()))
            else:
                found.extend(_menu_controls(action.menu(), name))
        elif name not in LEFT_OUT:
            found.append(Control(f"menu:{name}", "action", action))
    return found


def _widget_kind(widget: QWidget) -> str | None:
    if widget.objectName().startswith("qt_"):  # Qt's own: dock title buttons, extensions
        return None
    if isinstance(widget, QAbstractSpinBox):
        return "spin"
    if isinstance(widget, QComboBox):
        return "combo"
    if isinstance(widget, QAbstractSlider) and not isinstance(widget, QScrollBar):
        return "slider"
    if isinstance(widget, QListWidget):
        return "list"
    if isinstance(widget, QToolButton) and widget.defaultAction() is not None:
        return None  # a toolbar's button for one of its actions: fuzzed as the action
    if isinstance(widget, QAbstractButton) and not isinstance(widget.parent(), QComboBox):
        return "button"
    return None


def discover(window) -> list[Control]:
    """Every control of ``window``'s menus, toolbars and docks, in a fixed order."""
    controls: list[Control] = []
    for action in window.menuBar().actions():
        if action.menu() is not None:
            controls.extend(_menu_controls(action.menu(), _text(action)))
    containers = [("toolbar", tb, tb.windowTitle()) for tb in window.findChildren(QToolBar)]
    containers += [("dock", d, d.windowTitle()) for d in window.findChildren(QDockWidget)]
    for prefix, container, title in containers:
        if isinstance(container, QDockWidget):
            controls.append(Control(f"dock:{title}/tab", "tab", container))
        if isinstance(container, QToolBar):
            for action in container.actions():
                if action.isSeparator() or isinstance(action, QWidgetAction):
                    continue
                controls.append(Control(f"toolbar:{title}/{_text(action)}", "action", action))
        for widget in container.findChildren(QWidget):
            kind = _widget_kind(widget)
            if kind is not None:
                name = f"{prefix}:{title}/{_widget_label(widget)}"
                controls.append(Control(name, kind, widget))
    counts: Counter[str] = Counter()
    named = []
    for control in controls:  # the same label twice (two "Remove" buttons): numbered
        counts[control.name] += 1
        suffix = f"#{counts[control.name]}" if counts[control.name] > 1 else ""
        named.append(Control(control.name + suffix, control.kind, control.target))
    return named
