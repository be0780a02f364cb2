"""Several SH meshes lighting each other: each one's local environment kept up to date.

A :class:`Neighbourhood` holds one :class:`~shvis.shading.neighbours.Body` per
:class:`~shvis.render.mesh_controller.SHMeshController` (built once: one Embree scene per mesh
in its own frame) and, on :meth:`Neighbourhood.update` -- called whenever a mesh moved or
the far light changed -- takes every mesh's pose from its actor, ray-casts every mesh's
cube map over the others (:func:`~shvis.shading.neighbours.local_environments`) and hands
each controller its change of light (:meth:`SHMeshController.set_neighbour_light`): a
few uniforms per mesh, no vertex data. An object moving closer to another darkens the
side facing it; one moved far away changes nothing (Lambert's rule). Meshes with mirror
parts also get what they see of the others and of the lamp as a small lat-long map
(:meth:`SHMeshController.set_neighbour_view`), so the neighbours appear in reflections.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from shvis.lighting.local import NearLight
from shvis.render.mesh_controller import SHMeshController
from shvis.shading.neighbours import (
    FACE_SIZE,
    VIEW_HEIGHT,
    Body,
    local_environments,
    neighbour_view,
)


class Neighbourhood:
    """The meshes of one view lighting each other through per-object cube maps."""

    def __init__(
        self,
        controllers: Sequence[SHMeshController],
        face_size: int = FACE_SIZE,
        emitters: Sequence[NearLight] = (),
        reflected: Sequence[NearLight] = (),
        view_height: int = VIEW_HEIGHT,
    ) -> None:
        self.controllers = list(controllers)
        self.face_size = int(face_size)
        #: Emitters in the cube maps (their light on the meshes), and emitters only the
        #: mirrors show (a lamp that lights the meshes its own way, distance-weighted).
        self.emitters = tuple(emitters)
        self.reflected = tuple(reflected)
        self.view_height = int(view_height)
        self.bodies = [self._body(c) for c in self.controllers]

    def update(self, render: bool = True) -> list[np.ndarray]:
        """Recompute and apply every mesh's local environment; returns the changes."""
        if not self.controllers:
            return []
        for k, ctrl in enumerate(self.controllers):
            body = self.bodies[k]
            posed = ctrl.baked is not body.baked  # a keyframed part moved: a new shape
            if posed or not np.array_equal(ctrl.clear_faces(), body.clear):  # or new glass
                body.close()
                self.bodies[k] = self._body(ctrl)
        for body, ctrl in zip(self.bodies, self.controllers, strict=True):
            body.move(ctrl.rotation, ctrl.translation)
            body.albedo = np.asarray(ctrl.state.albedo, dtype=np.float64)
        lmax = max(c.lmax for c in self.controllers)
        far = self.controllers[0].world_light
        changes = local_environments(self.bodies, far, lmax, self.face_size, self.emitters)
        for index, (ctrl, change) in enumerate(zip(self.controllers, changes, strict=True)):
            ctrl.set_neighbour_light(change, render=False)
            if ctrl.has_mirrors:
                seen = (*self.emitters, *self.reflected)
                view = neighbour_view(index, self.bodies, far, self.view_height, seen)
                ctrl.set_neighbour_view(view, render=False)
        if render:
            self.controllers[0].plotter.render()
        return changes

    @staticmethod
    def _body(ctrl: SHMeshController) -> Body:
        """The ray-cast stand-in of one mesh: glass parts are seen through."""
        return Body(ctrl.baked, albedo=ctrl.state.albedo, clear=ctrl.clear_faces())

    def clear(self, render: bool = True) -> None:
        """Back to the far light alone for every mesh; the scenes are released."""
        for ctrl in self.controllers:
            if ctrl.actor is not None:
                ctrl.set_neighbour_light(None, render=False)
                ctrl.set_neighbour_view(None, render=False)
        self.close()
        if render and self.controllers:
            self.controllers[0].plotter.render()

    def close(self) -> None:
        """Release the Embree scenes."""
        for body in self.bodies:
            body.close()
        self.bodies = []
