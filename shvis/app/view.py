"""The main 3-D view: one more observer of the model, drawing SH meshes and the skybox."""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.app.model import SceneModel
from shvis.bake.baked import BakedMesh
from shvis.render.legend import Legend
from shvis.render.mesh_controller import SHMeshController
from shvis.render.neighbourhood import Neighbourhood
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_lamp_actor
from shvis.render.skybox import Skybox


class SceneView:
    """Keeps a plotter in sync with a :class:`SceneModel`."""

    def __init__(self, model: SceneModel, plotter: pv.Plotter) -> None:
        self.model = model
        self.plotter = plotter
        self.meshes: list[SHMeshController] = []
        self.skybox: Skybox | None = None
        self._glyphs = None
        self._glyph_source: int | None = None
        self._outline = None
        self._lamp_actors: list = []
        #: The visible meshes lighting each other, while the model asks for it.
        self.neighbourhood: Neighbourhood | None = None
        self.legend = Legend(plotter)
        #: The window's multisampling, which glass (depth peeling) turns off while shown.
        self._multisamples = plotter.render_window.GetMultiSamples()
        self._slots = {
            "environment": self.on_environment,
            "light": self.on_light,
            "display": self.on_display,
            "meshes": self.on_meshes,
            "selection": self.on_selection,
            "visibility": self.on_visibility,
            "pose": self.on_pose,
            "lamp": self.on_lamp,
        }
        for name, slot in self._slots.items():
            getattr(model.events, name).connect(slot)
        self.on_environment()
        self.on_meshes()

    def disconnect(self) -> None:
        """Stop observing the model (before the plotter closes)."""
        for name, slot in self._slots.items():
            getattr(self.model.events, name).disconnect(slot)

    def on_environment(self) -> None:
        """Rebuild the skybox for the new environment."""
        if self.skybox is not None:
            self.plotter.remove_actor(self.skybox.actor, render=False)
            self.skybox = None
        if self.model.environment is not None:
            self.skybox = Skybox(
                self.plotter, self.model.oriented_environment(), self.model.display
            )

    def on_light(self) -> None:
        """Push the rotated light (and the display state with it) to every mesh."""
        if self.model.environment is None or len(self.meshes) != len(self.model.meshes):
            self.on_meshes()
            return
        self._push()
        if self.skybox is not None:
            self.skybox.set_orientation(
                self.model.env_rotation() @ self.model.environment.orientation
            )
        self.plotter.render()

    def on_display(self) -> None:
        """Apply the display state, whole, to the meshes and the skybox."""
        if len(self.meshes) != len(self.model.meshes):
            self.on_meshes()
            return
        self._push()
        if self.skybox is not None:
            self.skybox.set_display(self.model.display)
        self._show_legend()
        self._update_glyphs()
        self.plotter.render()

    def mesh_state(self, index: int):
        """The display state mesh ``index`` shows.

        ``error`` needs the mesh's reference; without one (stale or not traced yet)
        ``sh_ao`` stands in.
        """
        display = self.model.display
        if display.parsed.kind == "error" and self.model.reference(index) is None:
            return display.replace(mode="sh_ao")
        return display

    def _show_legend(self) -> None:
        """The legend of the selected mesh's scale (a signed view: the first mesh's without one)."""
        index = self.model.selected
        state, top, signed_top = self.model.display, 0.0, 1.0
        ctrl = self.meshes[index] if index is not None and index < len(self.meshes) else None
        if state.parsed.kind == "error":
            if ctrl is None or ctrl.mode != "error":
                self.legend.hide()
                return
            top = ctrl.error_top
        elif state.parsed.signed and (ctrl or self.meshes):
            signed_top = (ctrl or self.meshes[0]).signed_top
        self.legend.show(state, top, signed_top)

    def _push(self) -> None:
        if self.model.environment is None:
            return
        light, lights = self.model.light(), self.model.lights()
        for index, (ctrl, entry) in enumerate(zip(self.meshes, self.model.meshes, strict=True)):
            reference = self.model.reference(index)
            ctrl.update(
                state=self.mesh_state(index),
                light=light,
                rotation=entry.rotation,
                lights=lights,
                reference=reference,
                render=False,
            )
            if reference is None:
                ctrl.clear_reference(render=False)
            ctrl.set_reflections(
                self.model.oriented_environment() if entry.materials else None,
                entry.materials,
                render=False,
            )
            if not np.array_equal(ctrl.translation, entry.translation):
                ctrl.set_translation(entry.translation, render=False)
        self._update_neighbours()
        self._sync_depth_peeling()
        self._show_legend()

    def _sync_depth_peeling(self) -> None:
        """Depth peeling (glass parts turn it on) only while some mesh has glass."""
        renderer = self.plotter.renderer
        if renderer.GetUseDepthPeeling() and not any(c.has_glass for c in self.meshes):
            renderer.SetUseDepthPeeling(False)
            self.plotter.render_window.SetMultiSamples(self._multisamples)

    def _update_neighbours(self) -> None:
        """Each visible mesh's light with what the others change of it (or without)."""
        lit = [c for c, e in zip(self.meshes, self.model.meshes, strict=False) if e.visible]
        # one mesh alone still mirrors the lamps
        wanted = self.model.neighbours and (len(lit) >= 2 or any(c.has_mirrors for c in lit))
        if self.neighbourhood is not None and (not wanted or self.neighbourhood.controllers != lit):
            self.neighbourhood.clear(render=False)
            self.neighbourhood = None
        if wanted:
            if self.neighbourhood is None:
                self.neighbourhood = Neighbourhood(lit)
            self.neighbourhood.reflected = self.model.lamps  # they light the meshes themselves
            self.neighbourhood.update(render=False)

    def on_meshes(self) -> None:
        """Rebuild the SH actors for the model's meshes (all built before any is swapped)."""
        first = not self.meshes
        built: list[SHMeshController] = []
        if self.model.environment is not None:
            light, lights = self.model.light(), self.model.lights()
            try:
                for index, entry in enumerate(self.model.meshes):
                    ctrl = SHMeshController(
                        self.plotter,
                        entry.baked,
                        light,
                        self.mesh_state(index),
                        lights=lights,
                        reference=self.model.reference(index),
                        keyframes=entry.keyframes,
                        pose=entry.pose,
                        lamps=self.model.lamps,
                        lamp_strength=self.model.lamp_strength,
                        progressive=True,  # a turn returns at once; refine() brings the rest
                    )
                    ctrl.set_rotation(entry.rotation, render=False)
                    ctrl.set_translation(entry.translation, render=False)
                    if entry.materials:
                        ctrl.set_reflections(
                            self.model.oriented_environment(), entry.materials, render=False
                        )
                    built.append(ctrl)
            except Exception:
                for ctrl in built:
                    ctrl.remove()
                raise
        grew = len(built) > len(self.meshes)
        for ctrl in self.meshes:
            ctrl.remove()
        self.meshes = built
        self._update_neighbours()
        self._show_legend()
        self.on_visibility(render=False)
        if first and self.model.meshes:
            set_view(self.plotter, self.model.meshes[0].baked, "iso")
        elif grew:
            self.plotter.reset_camera(render=False)  # a mesh joined: keep every mesh in view
        self.on_selection()

    def on_lamp(self) -> None:
        """Light every mesh with the model's lamps and draw each as a glowing sphere."""
        if len(self.meshes) != len(self.model.meshes):
            self.on_meshes()
        for ctrl in self.meshes:
            ctrl.set_lamps(self.model.lamps, self.model.lamp_strength, render=False)
        # the references follow the lamps: stale ones go, one traced with these lamps (none
        # after an Add, the old one again once they are off) comes back; mirrors and
        # neighbours see the lamps where they now are
        self._push()
        for actor in self._lamp_actors:
            self.plotter.remove_actor(actor, render=False)
        exposure = self.model.display.exposure
        self._lamp_actors = [
            add_lamp_actor(self.plotter, lamp, exposure) for lamp in self.model.lamps
        ]
        self.plotter.render()

    @property
    def lamp_actors(self) -> list:
        """The glowing spheres drawn for the model's lamps, in their order."""
        return list(self._lamp_actors)

    def on_pose(self) -> None:
        """Move every keyframed mesh's part to its pose (the shader blends the keyframes)."""
        for ctrl, entry in zip(self.meshes, self.model.meshes, strict=False):
            if entry.keyframes is not None and ctrl.pose != entry.pose:
                ctrl.set_pose(entry.pose, render=False)
        self._update_neighbours()  # a part moved: the others see its new shape
        self.plotter.render()

    def on_visibility(self, render: bool = True) -> None:
        """Show exactly the meshes the model marks visible."""
        for ctrl, entry in zip(self.meshes, self.model.meshes, strict=False):
            ctrl.set_visible(entry.visible, render=False)
        self._update_neighbours()  # a hidden mesh lights nothing
        if render:
            self.plotter.render()

    def on_selection(self) -> None:
        """Outline the selected mesh's bounding box (and refresh its glyphs)."""
        if self._outline is not None:
            self.plotter.remove_actor(self._outline, render=False)
            self._outline = None
        index = self.model.selected
        if self.model.highlighted and index is not None and index < len(self.meshes):
            box = pv.Box(self.meshes[index].actor.GetBounds()).outline()
            self._outline = self.plotter.add_mesh(
                box, color="yellow", line_width=2, reset_camera=False, pickable=False, render=False
            )
        self._update_glyphs()
        self.plotter.render()

    def _update_glyphs(self) -> None:
        """Bent-normal arrows of the selected mesh, turned with it (rebuilt on a new mesh)."""
        entry = self.model.selected_mesh()
        wanted = None
        if self.model.display.bent_normals and entry is not None:
            wanted = id(entry.baked)
        if self._glyphs is not None and self._glyph_source != wanted:
            self.plotter.remove_actor(self._glyphs, render=False)
            self._glyphs = None
        if wanted is None:
            return
        if self._glyphs is None:
            mesh = entry.baked
            step = max(1, mesh.n_points // 4000)
            pts = pv.PolyData(np.asarray(mesh.points)[::step])
            pts["bent"] = BakedMesh.from_polydata(mesh).bent_normal[::step]
            scale = 0.02 * float(np.linalg.norm(np.ptp(np.asarray(mesh.points), axis=0)))
            glyphs = pts.glyph(orient="bent", scale=False, factor=scale, geom=pv.Arrow())
            self._glyphs = self.plotter.add_mesh(
                glyphs, color="orange", reset_camera=False, pickable=False, render=False
            )
            self._glyph_source = wanted
        index = self.model.selected
        if index is not None and index < len(self.meshes):
            actor = self.meshes[index].actor
            self._glyphs.SetUserMatrix(actor.GetUserMatrix())
            self._glyphs.SetPosition(actor.GetPosition())
            self._glyphs.SetOrientation(actor.GetOrientation())

    def refine(self) -> bool:
        """Show the lights' shadows traced in the background since the last call.

        After a turn each mesh shows its shadows' estimate at once
        (:class:`~shvis.bake.progressive_shadows.ProgressiveShadows`); the window calls this
        on a timer, and the view renders when some mesh took in traced vertices.
        """
        changed = False
        for ctrl in self.meshes:
            changed |= ctrl.refine(render=False)
        if changed:
            self.plotter.render()
        return changed

    @property
    def refining(self) -> bool:
        """Whether some mesh still shows estimated shadows for the current turn."""
        return any(ctrl.refining for ctrl in self.meshes)

    def finish_refinement(self) -> None:
        """Wait for every mesh's shadows to be fully traced, and show them."""
        if self.refining:
            for ctrl in self.meshes:
                ctrl.finish_refinement(render=False)
            self.plotter.render()

    def frame_seconds(self) -> float:
        """Time of the last render, from VTK's renderer."""
        return float(self.plotter.renderer.GetLastRenderTimeInSeconds())
