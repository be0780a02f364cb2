"""Spin boxes that refuse a number out of range with a message, never change it quietly.

Qt's spin boxes drop a keystroke that leaves the range (lmax 99 typed into a 0..20 box
shows 9), put the last value back when the text is below the minimum (rays 0 shows 256
again) and round to a fixed number of decimals. :class:`RangeSpinBox` and
:class:`RangeDoubleSpinBox` let any number be typed; when the edit ends (Enter, the focus
leaving, an arrow key) a number outside ``[minimum, maximum]`` is refused: the box shows
its last value again, :attr:`~RangeSpinBox.refusal` holds ``"NAME must be in [LOW, HIGH],
got X"`` until the next keystroke, and :attr:`~RangeSpinBox.refused` sends it once the edit
is over (queued: a dialog opened for it must not end the edit a second time). The value is
taken when the edit ends (no keyboard tracking), so nothing rewrites the text while it is
typed. A double box keeps :data:`DECIMALS` decimals and shows no trailing zeros (-1.2, not
-1.20).
"""

from __future__ import annotations

from PyQt5.QtCore import QTimer, pyqtSignal
from PyQt5.QtGui import QValidator
from PyQt5.QtWidgets import QDoubleSpinBox, QSpinBox

#: Decimals a :class:`RangeDoubleSpinBox` keeps (what is typed beyond is rounded).
DECIMALS = 6


class _Refusing:
    """The refusal logic shared by the integer and the double box (a mixin)."""

    def _follow_edits(self, name: str) -> None:
        self.name = name
        #: Why the last edit was refused; None once the user types again.
        self.refusal: str | None = None
        self.setKeyboardTracking(False)
        self.lineEdit().textEdited.connect(self._edited)

    def _edited(self, _text: str) -> None:
        self.refusal = None

    def _body(self, text: str) -> str:
        """``text`` without the prefix and the suffix."""
        if self.prefix() and text.startswith(self.prefix()):
            text = text[len(self.prefix()) :]
        if self.suffix() and text.endswith(self.suffix()):
            text = text[: -len(self.suffix())]
        return text.strip()

    def _number(self, text: str) -> float | None:
        raise NotImplementedError

    def validate(self, text: str, pos: int):
        """Qt's verdict, except that a whole number out of range may be typed."""
        state, text, pos = super().validate(text, pos)
        if state == QValidator.Invalid:
            body = self._body(text)
            if body in ("-", "+") or self._number(body) is not None:
                state = QValidator.Intermediate
        return state, text, pos

    def fixup(self, text: str) -> str:
        """The edit ended on text Qt does not take: refuse a number out of range, say why."""
        body = self._body(text)
        value = self._number(body)
        if value is None or self.minimum() <= value <= self.maximum():
            return super().fixup(text)
        low, high = self.textFromValue(self.minimum()), self.textFromValue(self.maximum())
        message = f"{self.name} must be in [{low}, {high}], got {body}"
        if self.specialValueText():
            message += f" ({low} stands for {self.specialValueText()})"
        self.refusal = message
        QTimer.singleShot(0, lambda: self.refused.emit(message))
        return text


class RangeSpinBox(_Refusing, QSpinBox):
    """An integer box whose out-of-range input is refused with a message (module doc)."""

    #: The message of an edit refused (sent after the edit ended).
    refused = pyqtSignal(str)

    def __init__(self, name: str, low: int, high: int, value: int, parent=None) -> None:
        super().__init__(parent)
        self._follow_edits(name)
        self.setRange(low, high)
        self.setValue(value)

    def _number(self, text: str) -> float | None:
        value, ok = self.locale().toLongLong(text)
        return float(value) if ok else None


class RangeDoubleSpinBox(_Refusing, QDoubleSpinBox):
    """A double box with :data:`DECIMALS` decimals, trailing zeros hidden (module doc)."""

    #: The message of an edit refused (sent after the edit ended).
    refused = pyqtSignal(str)

    def __init__(
        self, name: str, low: float, high: float, value: float, step: float = 1.0, parent=None
    ) -> None:
        super().__init__(parent)
        self._follow_edits(name)
        self.setDecimals(DECIMALS)
        self.setRange(low, high)
        self.setSingleStep(step)
        self.setValue(value)

    def _number(self, text: str) -> float | None:
        value, ok = self.locale().toDouble(text)
        return value if ok else None

    def fixup(self, text: str) -> str:
        """More decimals than kept are rounded; a number out of range is refused."""
        value = self._number(self._body(text))
        if value is not None and self.minimum() <= value <= self.maximum():
            return self.prefix() + self.textFromValue(value) + self.suffix()
        return super().fixup(text)

    def textFromValue(self, value: float) -> str:
        """``value`` with up to :data:`DECIMALS` decimals, no trailing zeros."""
        text = self.locale().toString(round(value, self.decimals()), "f", self.decimals())
        if abs(value) >= 1000.0:
            text = text.replace(self.locale().groupSeparator(), "")
        point = self.locale().decimalPoint()
        if point in text:
            text = text.rstrip("0").rstrip(point)
        return "0" if text in ("-0", "") else text
