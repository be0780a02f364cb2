"""Undo and redo of the user's changes to a :class:`~shvis.app.model.SceneModel`, free of Qt.

An :class:`UndoStack` follows the model's ``display``, ``light``, ``lamp`` and ``pose``
events and compares the model's :meth:`~shvis.app.model.SceneModel.snapshot` (display
state, environment angles, lamps, each mesh's rotation, translation and pose) with the
one it holds: whenever they differ, the one held is pushed as a step, so every setter and
every control is covered without wiring each. An event that changes none of these fields
(a control showing the model again) adds no step. Between :meth:`UndoStack.begin_group`
and :meth:`UndoStack.end_group` (a mouse button held: a slider or a view drag) all
changes make one step. A new change clears what could be redone.
"""

from __future__ import annotations

from shvis.app.model import SceneModel, SceneSnapshot

#: Steps kept; older ones are dropped.
MAX_STEPS = 200
#: The model events after which the stack looks for a change.
EVENTS = ("display", "light", "lamp", "pose")


class UndoStack:
    """Undo and redo of ``model``'s snapshot fields (module docstring)."""

    def __init__(self, model: SceneModel) -> None:
        self.model = model
        self.undo_steps: list[SceneSnapshot] = []
        self.redo_steps: list[SceneSnapshot] = []
        self._held = model.snapshot()
        self._depth = 0  # nested groups open
        self._pushed_in_group = False
        self._restoring = False
        for name in EVENTS:
            getattr(model.events, name).connect(self._changed)

    def disconnect(self) -> None:
        """Stop following the model."""
        for name in EVENTS:
            getattr(self.model.events, name).disconnect(self._changed)

    @property
    def can_undo(self) -> bool:
        """Whether there is a step to undo."""
        return bool(self.undo_steps)

    @property
    def can_redo(self) -> bool:
        """Whether there is an undone step to redo."""
        return bool(self.redo_steps)

    def clear(self) -> None:
        """Forget every step (a new scene: a session opened); the model now is the start."""
        self.undo_steps.clear()
        self.redo_steps.clear()
        self._held = self.model.snapshot()

    def begin_group(self) -> None:
        """Changes from now until :meth:`end_group` are one step (groups nest)."""
        if self._depth == 0:
            self._pushed_in_group = False
        self._depth += 1

    def end_group(self) -> None:
        """Close the group :meth:`begin_group` opened (an unmatched call is ignored)."""
        self._depth = max(0, self._depth - 1)

    def undo(self) -> bool:
        """Put the model back as it was before the last step; False when there is none."""
        return self._move(self.undo_steps, self.redo_steps)

    def redo(self) -> bool:
        """Make the last undone step again; False when there is none."""
        return self._move(self.redo_steps, self.undo_steps)

    def _move(self, source: list[SceneSnapshot], target: list[SceneSnapshot]) -> bool:
        if not source:
            return False
        self._pushed_in_group = False  # a drag that goes on after this is a new step
        step = source.pop()
        target.append(self.model.snapshot())
        self._restoring = True
        try:
            self.model.restore(step)
        finally:
            self._restoring = False
        self._held = self.model.snapshot()
        return True

    def _changed(self) -> None:
        if self._restoring:
            return
        now = self.model.snapshot()
        if now == self._held:
            return
        if not (self._depth and self._pushed_in_group):
            self.undo_steps.append(self._held)
            del self.undo_steps[:-MAX_STEPS]
            self._pushed_in_group = self._depth > 0
        self.redo_steps.clear()
        self._held = now
