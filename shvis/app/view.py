"""The main 3-D view: one more observer of the model, drawing SH meshes and the skybox."""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.app.model import SceneModel
from shvis.render.scene import set_view
from shvis.render.sh_actor import SHMeshController, add_sh_mesh
from shvis.render.skybox import Skybox


class SceneView:
    """Keeps a plotter in sync with a :class:`SceneModel`."""

    def __init__(self, model: SceneModel, plotter: pv.Plotter) -> None:
        self.model = model
        self.plotter = plotter
        self.meshes: list[SHMeshController] = []
        self.skybox: Skybox | None = None
        self._glyphs = None
        self._outline = None
        self._slots = {
            "environment": self.on_environment,
            "light": self.on_light,
            "display": self.on_display,
            "meshes": self.on_meshes,
            "selection": self.on_selection,
        }
        for name, slot in self._slots.items():
            getattr(model.events, name).connect(slot)
        self.on_environment()
        self.on_meshes()

    def disconnect(self) -> None:
        """Stop observing the model (before the plotter closes)."""
        for name, slot in self._slots.items():
            getattr(self.model.events, name).disconnect(slot)

    def _display_kwargs(self) -> dict:
        d = self.model.display
        return {
            "mode": d.mode,
            "exposure": d.exposure,
            "operator": d.operator,
            "gamma": d.gamma,
            "sh_scale": d.sh_scale,
        }

    def on_environment(self) -> None:
        """Rebuild the skybox for the new environment."""
        if self.skybox is not None:
            self.plotter.remove_actor(self.skybox.actor)
            self.skybox = None
        if self.model.environment is not None:
            d = self.model.display
            self.skybox = Skybox(
                self.plotter, self.model.oriented_environment(), d.exposure, d.operator, d.gamma
            )

    def on_light(self) -> None:
        """Upload the rotated light to every mesh (rebuild when lmax changed)."""
        if self.model.environment is None:
            return
        if any(
            ctrl.lmax != min(self.model.lmax, entry.lmax)
            for ctrl, entry in zip(self.meshes, self.model.meshes, strict=False)
        ):
            self.on_meshes()  # a different lmax needs other shaders
            return
        light = self.model.light()
        for ctrl in self.meshes:
            ctrl.set_light(light, render=False)
        if self.skybox is not None:
            self.skybox.set_orientation(
                self.model.env_rotation() @ self.model.environment.orientation
            )
        self.plotter.render()

    def on_display(self) -> None:
        """Push display settings to the meshes and the skybox."""
        d = self.model.display
        for ctrl in self.meshes:
            ctrl.set_display(
                render=False,
                **self._display_kwargs(),
                ao_exponent=d.ao_exponent if d.ao_exponent is not None else None,
            )
        if self.skybox is not None:
            self.skybox.set_display(d.exposure, d.operator, d.gamma)
        self._update_glyphs()
        self.plotter.render()

    def on_meshes(self) -> None:
        """Rebuild the SH actors for the model's meshes."""
        first = not self.meshes
        for ctrl in self.meshes:
            self.plotter.remove_actor(ctrl.actor)
            if ctrl._cpu_actor is not None:
                self.plotter.remove_actor(ctrl._cpu_actor)
        self.meshes = []
        if self.model.environment is None:
            return
        light = self.model.light()
        for entry in self.model.meshes:
            lmax = min(self.model.lmax, entry.lmax)
            self.meshes.append(
                add_sh_mesh(
                    self.plotter,
                    entry.baked,
                    light[: (lmax + 1) ** 2],
                    lmax=lmax,
                    **self._display_kwargs(),
                )
            )
            if not np.allclose(entry.rotation, np.eye(3)):
                self.meshes[-1].set_rotation(entry.rotation, render=False)
        if first and self.model.meshes:
            set_view(self.plotter, self.model.meshes[0].baked, "iso")
        self.on_selection()

    def on_selection(self) -> None:
        """Outline the selected mesh's bounding box (and refresh its glyphs)."""
        if self._outline is not None:
            self.plotter.remove_actor(self._outline)
            self._outline = None
        index = self.model.selected
        if self.model.highlighted and index is not None and index < len(self.meshes):
            box = pv.Box(self.meshes[index].actor.GetBounds()).outline()
            self._outline = self.plotter.add_mesh(
                box, color="yellow", line_width=2, reset_camera=False, pickable=False
            )
        self._update_glyphs()
        self.plotter.render()

    def _update_glyphs(self) -> None:
        if self._glyphs is not None:
            self.plotter.remove_actor(self._glyphs)
            self._glyphs = None
        entry = self.model.selected_mesh()
        if not self.model.display.bent_normals or entry is None:
            return
        mesh = entry.baked
        step = max(1, mesh.n_points // 4000)
        pts = pv.PolyData(np.asarray(mesh.points)[::step])
        pts["bent"] = np.asarray(mesh.point_data["bent_normal"])[::step]
        scale = 0.02 * float(np.linalg.norm(np.ptp(np.asarray(mesh.points), axis=0)))
        glyphs = pts.glyph(orient="bent", scale=False, factor=scale, geom=pv.Arrow())
        self._glyphs = self.plotter.add_mesh(glyphs, color="orange", reset_camera=False)

    def frame_seconds(self) -> float:
        """Time of the last render, from VTK's renderer."""
        return float(self.plotter.renderer.GetLastRenderTimeInSeconds())
