"""Mouse modes of the main view: camera, environment trackball, and moving objects.

* ``"camera"`` -- VTK's trackball camera; a single click (press and release without
  moving) picks the mesh under the cursor and its nearest vertex (bounding box highlighted,
  the vertex's bake rays shown in the sample panel).
* ``"environment"`` -- drags turn the environment as the thesis' trackball: horizontal
  motion is yaw (0.5 degree per pixel), vertical motion is pitch; the camera stays.
* ``"object"`` -- VTK's trackball-actor style on the *selected* mesh only (the others are
  not pickable during the drag): left drag rotates, middle drag translates; its light
  follows the rotation as ``rotate(L, R^T)``, and the move is recorded in the model (the
  neighbours' light follows it). A lamp's glowing sphere can be dragged the same way;
  where it is let go that lamp goes.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv
from vtkmodules.vtkInteractionStyle import (
    vtkInteractorStyleTrackballActor,
    vtkInteractorStyleTrackballCamera,
    vtkInteractorStyleUser,
)
from vtkmodules.vtkRenderingCore import vtkPointPicker, vtkPropPicker

from shvis.app.model import SceneModel
from shvis.app.view import SceneView

MODES = ("camera", "environment", "object")
DEGREES_PER_PIXEL = 0.5


class Interaction:
    """Installs the mouse mode on the view's plotter; picks and drags go to the model."""

    def __init__(self, model: SceneModel, view: SceneView) -> None:
        self.model = model
        self.view = view
        self.iren = view.plotter.iren.interactor
        self.mode = "camera"
        self._press = None
        self._last = None
        self._styles = {
            "camera": vtkInteractorStyleTrackballCamera(),
            "environment": vtkInteractorStyleUser(),
            "object": vtkInteractorStyleTrackballActor(),
        }
        self._styles["object"].AddObserver("InteractionEvent", self._object_moved)
        # VTK's trackball style grabs the mouse focus on a press: the interactor's own
        # observers never see that button's release, the style's EndInteractionEvent does
        self._styles["camera"].AddObserver("EndInteractionEvent", self._on_release)
        self._styles["object"].AddObserver("EndInteractionEvent", self._all_pickable)
        self._styles["object"].AddObserver("EndInteractionEvent", self._lamp_dragged)
        self.iren.AddObserver("LeftButtonPressEvent", self._on_press, 10.0)
        self.iren.AddObserver("LeftButtonReleaseEvent", self._on_release, 10.0)
        self.iren.AddObserver("MouseMoveEvent", self._on_move, 10.0)
        self.set_mode("camera")

    def set_mode(self, mode: str) -> None:
        """Switch the mouse mode (see the module docstring)."""
        if mode not in MODES:
            raise ValueError(f"mouse mode must be one of {', '.join(MODES)}, got {mode!r}")
        self.mode = mode
        self._all_pickable()
        self.iren.SetInteractorStyle(self._styles[mode])

    def _on_press(self, obj, event) -> None:
        self._press = self._last = self.iren.GetEventPosition()
        if self.mode == "object":  # runs before the style looks for an actor to move
            selected = self.model.selected
            for index, ctrl in enumerate(self.view.meshes):
                for actor in ctrl.actors():
                    actor.SetPickable(index == selected)

    def _all_pickable(self, obj=None, event=None) -> None:
        for ctrl in self.view.meshes:
            for actor in ctrl.actors():
                actor.PickableOn()

    def _lamp_dragged(self, obj=None, event=None) -> None:
        """A lamp's sphere was dragged: put that lamp where it was left."""
        lamps = list(self.model.lamps)
        for k, (actor, lamp) in enumerate(zip(self.view.lamp_actors, lamps, strict=False)):
            m = pv.array_from_vtkmatrix(actor.GetMatrix())
            if not np.allclose(m, np.eye(4)):  # turned and moved as the style moved it
                lamps[k] = lamp.transformed(m[:3, :3], m[:3, 3])
        if lamps != list(self.model.lamps):
            self.model.set_lamps(lamps)  # redrawn there, lit anew

    def _on_release(self, obj, event) -> None:
        pos = self.iren.GetEventPosition()
        if self._press is not None and self.mode == "camera" and pos == self._press:
            self.pick(*pos)
        self._press = None

    def _on_move(self, obj, event) -> None:
        if self.mode != "environment" or self._press is None:
            return
        x, y = self.iren.GetEventPosition()
        dx, dy = x - self._last[0], y - self._last[1]
        self._last = (x, y)
        yaw, pitch, roll = self.model.env_angles
        self.model.set_env_angles(
            yaw + DEGREES_PER_PIXEL * dx,
            max(-90.0, min(90.0, pitch - DEGREES_PER_PIXEL * dy)),
            roll,
        )

    def pick(self, x: int, y: int) -> int | None:
        """Select the mesh under display position (x, y) and its nearest vertex."""
        renderer = self.view.plotter.renderer
        picker = vtkPropPicker()
        picker.Pick(x, y, 0, renderer)
        actor = picker.GetActor()
        index = next((i for i, ctrl in enumerate(self.view.meshes) if actor in ctrl.actors()), None)
        if actor is None or index is None:
            self.model.set_selected(None)
            return None
        points = vtkPointPicker()
        points.PickFromListOn()
        points.AddPickList(actor)
        points.Pick(x, y, 0, renderer)
        vertex = points.GetPointId()
        self.model.set_selected(index, vertex if vertex >= 0 else None)
        return index

    def _object_moved(self, obj, event) -> None:
        index = self.model.selected
        if index is None or index >= len(self.view.meshes):
            return
        ctrl = self.view.meshes[index]
        ctrl.follow_actor(render=False)
        entry = self.model.meshes[index]
        rotation, translation = ctrl.rotation, ctrl.translation
        if not (
            np.array_equal(rotation, entry.rotation)
            and np.array_equal(translation, entry.translation)
        ):  # panels, light, the neighbours' light, render
            self.model.set_mesh_placement(index, rotation, translation)
        self.view.on_selection()
