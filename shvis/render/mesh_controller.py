"""The state of one SH-lit mesh in a plotter and the uniforms it sets: :class:`SHMeshController`.

The controller holds what a mesh is shown with -- the world-frame SH light (n^2, 3), the
object's rotation (object -> world, 3x3) and translation (world units), extracted lights,
near lamps, mirror materials, a keyframe pose (degrees), the neighbours' change of light
and the ray-traced reference -- and shows one :class:`~shvis.shading.display.DisplayState`,
applied whole by :meth:`SHMeshController.update`. The bake is read through one
:class:`~shvis.bake.baked.BakedMesh` (:attr:`SHMeshController.bake`, a new one per pose).

Every number of the state is a uniform (no recompile); the branches it takes -- mode
kind, signed view, AO power, tone operator, encoding, response -- are compiled in as
constants (:mod:`shvis.render.variant`), one program per variant, kept by VTK's shader
cache. What fixes the program -- lmax, the light and lamp counts, keyframes, mirrors --
builds a new :class:`~shvis.render.program.SHProgram` (checked first against the context,
:mod:`shvis.render.gpu_budget`) and then applies the same state, so nothing else changes
with it. The ``cpu_reference``, ``error`` and ``ringing`` views swap in a
:class:`~shvis.render.cpu_actor.CpuActor`.

Lights taken out of the map (:class:`~shvis.lighting.DirectionalLight`, world frame) add
their shadowed direct term (``shaders/sh_lights_impl.glsl``): three slots after the bent
normal hold its R, G and B irradiance per vertex (every light's ``E_kc C_kc`` summed, the
cosine visibility traced by Embree whenever a light's direction in the object frame
changes), uploaded with the vertex data. With ``progressive=True`` (the workbench) a turn
shows at once :class:`~shvis.bake.progressive_shadows.ProgressiveShadows`' estimate and the
exact shadows come in from a background trace, chunk by chunk, through
:meth:`SHMeshController.refine` (called on a timer; :meth:`~SHMeshController.finish_refinement`
waits for them); otherwise every turn is traced at once.

Keyframed bakes (:class:`~shvis.bake.keyframes.KeyframeBake`: a part moving on a hinge)
upload the two keyframes around the pose as two slot sets and blend them in the shader by
the uniform ``shvisBlend`` (``shaders/sh_blend_impl.glsl``); :meth:`SHMeshController.set_pose`
moves the part's points, sets the blend and re-uploads the sets only when the pose crosses
a keyframe. The CPU reference interpolates the same keyframes in numpy
(:meth:`~shvis.bake.keyframes.KeyframeBake.at`).

Near lamps (:class:`~shvis.lighting.local.SphereLight` or ``RectLight``, world frame, up to
:data:`~shvis.render.gpu_budget.MAX_LAMPS`) add the thesis' distance-weighted SH term each
(``shaders/sh_local_impl.glsl``): a lamp's SH seen from the mesh's centre, weighted per
vertex in the shader by ``(|c - o|^2 / |c - p|^2)^s``. Where they are is uniforms.

Mirror parts (:class:`~shvis.lighting.reflection.Material` by ``part_id``,
:meth:`SHMeshController.set_reflections`) carry their normal, ``f0`` and specular weight
as more slots and blend in the environment looked up along the reflected ray, by a
Schlick Fresnel term (``shaders/sh_reflect_*.glsl``); the CPU reference does the same.

Frames: the transfer lives in the mesh's object frame. With the object turned by
``R_obj`` (the actor's orientation) the light it needs is ``L' = rotate(L, R_obj^T)``
where ``L`` are world-frame light coefficients (``Environment.project`` already includes
the environment's orientation).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyvista as pv

from shvis.accuracy.error import below_reference_noise, error_scale_top, metric_error
from shvis.accuracy.metric import Metric
from shvis.accuracy.reference import ReferenceIrradiance
from shvis.bake.baked import BakedMesh
from shvis.bake.keyframes import KeyframeBake
from shvis.bake.light_visibility import light_irradiance
from shvis.bake.progressive_shadows import ProgressiveShadows
from shvis.lighting.environment import Environment
from shvis.lighting.lights import DirectionalLight
from shvis.lighting.local import LocalLighting, NearLight, local_lighting
from shvis.lighting.reflection import Material, part_materials
from shvis.render._vtk import vtkActor
from shvis.render.cpu_actor import CpuActor, error_picture, reference_picture
from shvis.render.gl import gl_limits
from shvis.render.gpu_budget import MAX_LIGHTS, check_gpu_fit, texture_width
from shvis.render.program import ResponseTexture, SHProgram, SlotLayout, tonemap_uniforms
from shvis.render.variant import ShadingVariant, shading_variant
from shvis.sh import rotate, rotation_blocks
from shvis.sh.conventions import check_coeffs, check_rotation, lmax_of
from shvis.sh.zonal import clamped_cosine_zh
from shvis.shading.display import CPU_KINDS, DisplayState, coefficient_mask
from shvis.shading.shade import (
    Mirror,
    ObjectLight,
    display_colors,
    model_irradiance,
    neighbour_layers,
    shade_display,
    signed_scale_top,
    signed_stops,
)


class SHMeshController:
    """The handle of one SH-lit mesh in a plotter: light, rotation and display state."""

    def __init__(
        self,
        plotter: pv.Plotter,
        baked: pv.PolyData,
        light: np.ndarray,
        state: DisplayState | None = None,
        path: str = "auto",
        lights: tuple[DirectionalLight, ...] = (),
        reference: ReferenceIrradiance | None = None,
        keyframes: KeyframeBake | None = None,
        pose: float = 0.0,
        lamps: Sequence[NearLight] = (),
        lamp_strength: float = 1.0,
        progressive: bool = False,
    ) -> None:
        self.keyframes = keyframes
        self._progressive = bool(progressive)
        self._lamps, self._lamp_strength = _check_lamps(lamps), float(lamp_strength)
        self._mirror_env: Environment | None = None
        self._materials: dict[int, Material] = {}
        self._pose = float(pose)
        if keyframes is not None:
            baked = keyframes.at(self._pose)
        #: The shown bake, read through its typed view (a new one per keyframe pose).
        self.bake = BakedMesh.from_polydata(baked)
        self.plotter = plotter
        self.path_request = path
        self._light_world = check_coeffs(light).astype(np.float64)
        self._neighbour_light: np.ndarray | None = None
        self._neighbour_view: np.ndarray | None = None
        self._visible = True
        self._rotation = np.eye(3)
        self._lights_world = _check_lights(lights)
        self.shadows = self._new_shadows()
        self._reference = reference
        self.error_top = 0.0  # top of the error mode's colour scale (fraction)
        #: Top of a band or coefficient view's scale (radiance, map units; 1 otherwise).
        self.signed_top = 1.0
        self.limits = gl_limits(plotter)
        self.response = ResponseTexture()
        state = state or DisplayState(lmax=min(self.baked_lmax, self.light_lmax))
        self.state = state
        self.shown = self._resolve(state)
        #: The program's actor in the plotter (None once removed).
        self.actor: vtkActor | None = None
        self._program: SHProgram | None = None
        self._cpu: CpuActor | None = None
        self._bracket: tuple[int, int] | None = None  # the keyframes in the slots
        self._install(self.shown.lmax)

    # ------------------------------------------------------------------ queries
    @property
    def baked(self) -> pv.PolyData:
        """The shown bake's polydata (a keyframed mesh's at its pose)."""
        return self.bake.to_polydata()

    @property
    def bake_mode(self) -> str:
        """The bake's mode (``"shadowed"``, ``"unshadowed+ao"``, ...)."""
        return self.bake.mode

    @property
    def baked_lmax(self) -> int:
        """Band limit of the bake's transfer."""
        return self.bake.lmax

    @property
    def lights(self) -> tuple[DirectionalLight, ...]:
        """The extracted lights (world frame) added to the SH light."""
        return self._lights_world

    @property
    def lamps(self) -> tuple[NearLight, ...]:
        """The near lamps (world frame)."""
        return self._lamps

    def local_lightings(self) -> tuple[LocalLighting, ...]:
        """Each lamp in the object frame: its SH at the mesh centre and per-vertex weights."""
        points = np.asarray(self.baked.points, dtype=np.float64)
        return tuple(
            local_lighting(local, points, origin, self.lmax, self._lamp_strength)
            for local, origin in self._lamps_in_object_frame()
        )

    def _lamps_in_object_frame(self) -> list[tuple[NearLight, np.ndarray]]:
        """Each lamp moved into the object frame, and the mesh centre it is seen from."""
        shift = self.translation
        low, high = self.baked.bounds[0::2], self.baked.bounds[1::2]
        centre = 0.5 * (np.asarray(low) + np.asarray(high))
        to_object = self._rotation.T
        return [(lamp.transformed(to_object, -to_object @ shift), centre) for lamp in self._lamps]

    @property
    def pose(self) -> float:
        """The keyframed part's angle (degrees; 0 without keyframes)."""
        return self._pose

    @property
    def reference(self) -> ReferenceIrradiance | None:
        """The ray-traced reference the ``error`` mode compares with (None: none set)."""
        return self._reference

    @property
    def light_lmax(self) -> int:
        """Band limit of the light coefficients held."""
        return lmax_of(self._light_world.shape[0])

    @property
    def max_lmax(self) -> int:
        """The largest lmax this mesh can show: bake and light both hold it."""
        return min(self.baked_lmax, self.light_lmax)

    @property
    def lmax(self) -> int:
        """Band limit of the program in use."""
        return self._program.layout.lmax

    @property
    def n(self) -> int:
        """Coefficients shown."""
        return (self.lmax + 1) ** 2

    @property
    def path(self) -> str:
        """Where the program reads the vertex data: ``"attributes"`` or ``"texture"``."""
        return self._program.path

    @property
    def mode(self) -> str:
        """Display mode shown."""
        return self.shown.mode

    @property
    def variant(self) -> ShadingVariant:
        """The branches compiled into the shown program (:mod:`shvis.render.variant`)."""
        return self._program.variant

    @property
    def rotation(self) -> np.ndarray:
        """The object's rotation (object -> world), as the light was last rotated for."""
        return self._rotation.copy()

    @property
    def vertex_uniforms(self):
        """VTK's custom vertex uniforms of this actor (for inspection and tests)."""
        return self._program.uniforms

    @property
    def cpu_actor(self):
        """The ``cpu_reference`` actor (None until that mode was shown)."""
        return self._cpu.actor if self._cpu is not None else None

    def actors(self) -> list:
        """Every VTK actor of this mesh in the plotter."""
        return [a for a in (self.actor, self.cpu_actor) if a is not None]

    @property
    def world_light(self) -> np.ndarray:
        """The far light's world-frame coefficients (n^2, 3), without the neighbours."""
        return self._light_world

    @property
    def translation(self) -> np.ndarray:
        """Where the object's origin is in the world (the actor's user matrix)."""
        matrix = self.actor.GetUserMatrix() if self.actor is not None else None
        return pv.array_from_vtkmatrix(matrix)[:3, 3] if matrix is not None else np.zeros(3)

    def local_light(self) -> np.ndarray:
        """Light in the object frame at the shown lmax: ``rotate(L, R_obj^T)`` (n, 3).

        ``L`` is the far light plus what the neighbours change of it
        (:meth:`set_neighbour_light`).
        """
        light = self._light_world[: self.n].copy()
        if self._neighbour_light is not None:
            k = min(self.n, len(self._neighbour_light))
            light[:k] += self._neighbour_light[:k]
        blocks = rotation_blocks(self._rotation.T, self.lmax)
        return rotate(light, None, blocks=blocks)

    def local_lights(self) -> tuple[DirectionalLight, ...]:
        """The lights in the object frame: each direction turned by ``R_obj^T``."""
        return tuple(light.rotated(self._rotation.T) for light in self._lights_world)

    def visibility(self, exact: bool = False) -> np.ndarray:
        """(N, K, 3) cosine visibility of each light per channel, object frame, as shown.

        With ``progressive`` shadows, after a turn and until :attr:`refining` ends, what is
        shown is :class:`~shvis.bake.progressive_shadows.ProgressiveShadows`' estimate;
        ``exact`` waits for the full trace (and shows it from the next :meth:`refine`).
        """
        shown = self.shadows.show(self.local_lights())
        return self.shadows.finish() if exact else shown

    @property
    def refining(self) -> bool:
        """Whether the lights' shadows are still being traced for the current turn."""
        return not self.shadows.converged

    def refine(self, render: bool = True) -> bool:
        """Show the shadows traced in the background since the last call; True if any.

        The workbench calls this on a timer while :attr:`refining`; a caller that needs the
        final picture now calls :meth:`finish_refinement`.
        """
        if not self.shadows.poll():
            return False
        self._show_shadows(render)
        return True

    def finish_refinement(self, render: bool = True) -> None:
        """Wait for the background trace of the shadows and show it (exact)."""
        if self.refining:
            self.shadows.finish()
            self._show_shadows(render)

    def cpu_colors(self) -> np.ndarray:
        """Per-vertex ``sh_ao`` colours (N, 3) uint8 of the CPU reference, current inputs."""
        return display_colors(self.baked, self.object_light(), self.shown.replace(mode="sh_ao"))

    def model_irradiance(self) -> np.ndarray:
        """Irradiance (N, 3) of the shown model (``sh_ao``: SH, AO rule, lights), CPU.

        The model's own: the lights' shadows fully traced (waiting for a refinement).
        """
        return model_irradiance(self.baked, self.object_light(exact=True), self.shown)

    def object_light(self, exact: bool = False) -> ObjectLight:
        """All that lights this mesh, in its object frame (for the CPU path).

        The shadows as shown, or with ``exact`` fully traced (:meth:`visibility`).
        """
        return ObjectLight(
            self.local_light(),
            self.local_lights(),
            self.visibility(exact),
            self.local_lightings(),
            self._mirror(),
        )

    def errors(self, metric: Metric | str = Metric.MEAN) -> np.ndarray:
        """Per-vertex relative error (N,) of :meth:`model_irradiance` against the reference.

        By ``metric`` (:func:`shvis.accuracy.error.metric_error`; ``mean``, the error view's,
        by default); raises without a reference.
        """
        if self._reference is None:
            raise ValueError("the error view needs a reference: set_reference() first")
        return metric_error(metric, self.model_irradiance(), self._reference)

    def below_noise(self) -> np.ndarray:
        """Vertices (N,) where the reference cannot tell the shown model's error from its noise.

        :func:`shvis.accuracy.error.below_reference_noise`; the error view draws them in
        :data:`~shvis.accuracy.error.BELOW_NOISE_COLOR`. Raises without a reference.
        """
        if self._reference is None:
            raise ValueError("the error view needs a reference: set_reference() first")
        return below_reference_noise(self.model_irradiance(), self._reference)

    def clear_faces(self) -> np.ndarray:
        """Faces (F,) of glass parts (transmission > 0): what the neighbours see through."""
        clear = [p for p, m in self._materials.items() if m.transmission > 0]
        first = np.asarray(self.baked.regular_faces)[:, 0]  # parts never share points
        return np.isin(self.bake.part_ids[first], clear)

    @property
    def has_glass(self) -> bool:
        """Whether some part lets light through (drawn translucent, with depth peeling)."""
        return any(m.transmission > 0 for m in self._materials.values())

    @property
    def has_mirrors(self) -> bool:
        """Whether some part has a mirror layer."""
        return bool(self._materials)

    # ------------------------------------------------------------------ changes
    def update(
        self,
        state: DisplayState | None = None,
        light: np.ndarray | None = None,
        rotation: np.ndarray | None = None,
        render: bool = True,
        lights: tuple[DirectionalLight, ...] | None = None,
        reference: ReferenceIrradiance | None = None,
    ) -> None:
        """Show ``state`` with the light, rotation, lights and reference given; None keeps.

        ``light``: world-frame SH; ``rotation``: the object's; ``lights``: extracted lights
        (world frame); ``reference``: the ``error`` mode's ray-traced reference.

        The reference holds for one orientation of the map relative to the object; the
        caller sets a fresh one (or :meth:`clear_reference`) when that changes. Everything
        is checked before anything changes: on an error the mesh shows what it showed before.
        """
        new_light = self._light_world if light is None else check_coeffs(light).astype(float)
        new_rotation = self._rotation if rotation is None else check_rotation(rotation)
        new_lights = self._lights_world if lights is None else _check_lights(lights)
        new_reference = self._reference if reference is None else reference
        new_state = self.state if state is None else state
        shown = self._resolve(new_state, lmax_of(new_light.shape[0]))
        rebuild = shown.lmax != self.lmax or _direct_slots(new_lights) != (
            self._program.layout.n_lights
        )
        if rebuild:
            self._check_fit(self._layout(shown.lmax, new_lights), len(self._lamps))
        if shown.parsed.kind == "error":
            _check_reference(new_reference, self.baked.n_points)
        self._light_world, self._rotation = new_light, new_rotation
        self._lights_world, self._reference = new_lights, new_reference
        self.state, self.shown = new_state, shown
        if rebuild:
            self._install(shown.lmax)
        self._place()
        self._apply_uniforms()
        if render:
            self.plotter.render()

    def set_display(self, render: bool = True, **changes) -> None:
        """Change display fields (see :class:`~shvis.shading.display.DisplayState`)."""
        self.update(state=self.state.replace(**changes), render=render)

    def set_light(self, light: np.ndarray, render: bool = True) -> None:
        """New world-frame light coefficients (n^2, 3)."""
        light = check_coeffs(light)
        if light.shape[0] < self.n:
            raise ValueError(f"light has {light.shape[0]} coefficients, this mesh shows {self.n}")
        self.update(light=light, render=render)

    def set_lights(self, lights: tuple[DirectionalLight, ...], render: bool = True) -> None:
        """New extracted lights (world frame; ``()``: pure SH)."""
        self.update(lights=tuple(lights), render=render)

    def set_reference(self, reference: ReferenceIrradiance, render: bool = True) -> None:
        """The ray-traced reference of every vertex for the ``error`` mode."""
        self.update(reference=reference, render=render)

    def clear_reference(self, render: bool = True) -> None:
        """Forget the reference (stale); the ``error`` mode falls back to ``sh_ao``."""
        self._reference = None
        if self.shown.parsed.kind == "error":
            self.update(state=self.state.replace(mode="sh_ao"), render=render)

    def set_reflections(
        self, env: Environment | None, materials: dict[int, Material], render: bool = True
    ) -> None:
        """Mirror layers per part (``{part_id: Material}``) of ``env`` (world-oriented).

        ``env=None`` or no materials: none. Only turning the same map (the environment's
        orientation) keeps the program; new materials or a new image rebuild it.
        """
        materials = dict(materials) if env is not None else {}
        for part, material in materials.items():
            if not isinstance(material, Material):
                raise ValueError(f"part {part}: a Material is needed, got {material!r}")
        if not materials and not self._materials:
            return  # diffuse before and after
        same_image = (
            self._mirror_env is not None and env is not None and env.data is self._mirror_env.data
        )
        unchanged = materials == self._materials and same_image
        self._mirror_env, self._materials = (env if materials else None), materials
        if unchanged:
            self._set_env_uniforms()  # only the orientation moved
        else:
            self._install(self.lmax)  # the slots hold each vertex's material, and the map
        if render:
            self.plotter.render()

    def set_lamps(
        self, lamps: Sequence[NearLight], strength: float | None = None, render: bool = True
    ) -> None:
        """The near lamps (world frame; ``()``: none) and their weighting strength.

        ``strength`` None keeps it. A new lamp count builds the program for it.
        """
        lamps = _check_lamps(lamps)
        if strength is not None and not np.isfinite(strength):
            raise ValueError(f"strength must be finite, got {strength}")
        recount = len(lamps) != len(self._lamps)
        if recount:
            self._check_fit(self._layout(self.lmax, self._lights_world), len(lamps))
        self._lamps = lamps
        if strength is not None:
            self._lamp_strength = float(strength)
        if recount:
            self._install(self.lmax)
        else:
            self._apply_uniforms()
        if render:
            self.plotter.render()

    def set_pose(self, angle_deg: float, render: bool = True) -> None:
        """Move the keyframed part to ``angle_deg`` and blend the keyframes around it."""
        if self.keyframes is None:
            raise ValueError("this mesh has no keyframes to pose")
        self._pose = float(angle_deg)
        self.bake = BakedMesh.from_polydata(self.keyframes.at(self._pose))
        points = np.asarray(self.baked.points)
        self._program.set_points(points)
        if self._cpu is not None:
            self._cpu.set_points(points)
        if self._lights_world:  # the geometry moved: the lights' shadows with it
            self.shadows.close()
            self.shadows = self._new_shadows()
        self._reference = None  # the reference was traced for another pose
        if self.shown.parsed.kind == "error":
            self.state, self.shown = (
                self.state.replace(mode="sh_ao"),
                self.shown.replace(mode="sh_ao"),
            )
        self._apply_uniforms()
        if render:
            self.plotter.render()

    def set_neighbour_light(self, change: np.ndarray | None, render: bool = True) -> None:
        """What the other objects change of this one's light: world SH (k, 3), or None.

        :func:`shvis.shading.neighbours.local_environment`'s result; added to the far light
        before it is turned into the object frame (GPU and CPU alike).
        """
        self._neighbour_light = None if change is None else check_coeffs(change).astype(float)
        self._apply_uniforms()
        if render:
            self.plotter.render()

    def set_visible(self, on: bool, render: bool = True) -> None:
        """Show or hide the mesh; it stays hidden through every later change."""
        self._visible = bool(on)
        self._show_cpu(self.shown.parsed.kind in CPU_KINDS)
        if render:
            self.plotter.render()

    def set_neighbour_view(self, rgba: np.ndarray | None, render: bool = True) -> None:
        """What this object's mirrors see of its neighbours: a world lat-long RGBA map.

        :func:`shvis.shading.neighbours.neighbour_view` (premultiplied; None: nothing).
        Shown over the mirrored environment by the shader and the CPU reference alike;
        only the texture's data changes.
        """
        self._neighbour_view = None if rgba is None else np.asarray(rgba, np.float32)
        if self._materials:
            self._program.show_neighbour_view(self._neighbour_view_rows())
        self._show_cpu(self.shown.parsed.kind in CPU_KINDS)
        if render:
            self.plotter.render()

    def set_translation(self, t, render: bool = True) -> None:
        """Move the object's origin to ``t`` (world units); the rotation stays."""
        m = pv.array_from_vtkmatrix(self.actor.GetUserMatrix())
        m[:3, 3] = np.asarray(t, dtype=np.float64)
        matrix = pv.vtkmatrix_from_array(m)
        for actor in self.actors():
            actor.SetUserMatrix(matrix)
        self._apply_uniforms()  # the lamp is seen from the new place
        if render:
            self.plotter.render()

    def set_rotation(self, R: np.ndarray, render: bool = True) -> None:
        """Turn the object by ``R`` (about its origin); the light follows as ``R^T``."""
        self.update(rotation=R, render=render)

    def follow_actor(self, render: bool = True) -> None:
        """Light the object for the rotation in the actor's own matrix.

        Used after the user turned it with VTK's actor interaction; ``R`` is the nearest
        rotation to the matrix's upper-left 3x3.
        """
        m = pv.array_from_vtkmatrix(self.actor.GetMatrix())[:3, :3]
        u, _, vt = np.linalg.svd(m)  # drop scale; nearest rotation
        r = u @ vt
        self._rotation = r if np.linalg.det(r) > 0 else u @ np.diag([1, 1, -1]) @ vt
        self._apply_uniforms()
        if render:
            self.plotter.render()

    def remove(self) -> None:
        """Take this mesh's actors out of the plotter."""
        for actor in self.actors():
            self.plotter.remove_actor(actor, render=False)
        self.actor = self._cpu = None
        self.shadows.close()

    # ------------------------------------------------------------------ internals
    def _new_shadows(self) -> ProgressiveShadows:
        """The lights' shadows of the shown bake, ordered and first guessed by its AO."""
        return ProgressiveShadows(self.baked, self.bake.ao, background=self._progressive)

    def _show_shadows(self, render: bool) -> None:
        """The shown shadows into the direct slots (and the CPU picture, when shown)."""
        if self._program.layout.n_lights:
            self._set_light_uniforms(self.shown.parsed.with_lights)
        self._show_cpu(self.shown.parsed.kind in CPU_KINDS)
        if render:
            self.plotter.render()

    def _resolve(self, state: DisplayState, light_lmax: int | None = None) -> DisplayState:
        light_lmax = self.light_lmax if light_lmax is None else light_lmax
        limit = min(self.baked_lmax, light_lmax)
        if state.lmax > limit:
            raise ValueError(
                f"lmax {state.lmax} exceeds what this mesh can show: bake lmax "
                f"{self.baked_lmax}, light lmax {light_lmax}"
            )
        return state.resolved(self.bake_mode, limit)

    def _place(self) -> None:
        """Set the actors' user matrix: this rotation, and the translation it had.

        A middle drag in VTK's trackball-actor style moves the object there.
        """
        current = self.actor.GetUserMatrix() if self.actor is not None else None
        m = pv.array_from_vtkmatrix(current) if current is not None else np.eye(4)
        m[:3, :3] = self._rotation
        matrix = pv.vtkmatrix_from_array(m)
        for actor in self.actors():
            actor.SetUserMatrix(matrix)

    def _layout(self, lmax: int, lights: Sequence[DirectionalLight]) -> SlotLayout:
        """The vertex slots a program for ``lmax`` and these lights needs here."""
        return SlotLayout(
            lmax, _direct_slots(lights), self.keyframes is not None, bool(self._materials)
        )

    def _check_fit(self, layout: SlotLayout, n_lamps: int) -> str:
        """The path ``layout`` with ``n_lamps`` lamps takes (``ValueError``: it cannot)."""
        return check_gpu_fit(
            layout.lmax,
            self.baked.n_points,
            self.limits,
            self.path_request,
            layout.n_lights,
            layout.extra_slots,
            lamps=n_lamps,
        )

    def _install(self, lmax: int) -> None:
        """Build the program for ``lmax`` and swap it in for the old actor."""
        layout = self._layout(lmax, self._lights_world)
        path = self._check_fit(layout, len(self._lamps))
        old = self.actor
        self._program = self._build(layout, path)
        self.actor = actor = self._program.actor
        if self.has_glass:  # alpha per vertex: the translucent pass, sorted by peeling
            actor.ForceTranslucentOn()
            self.plotter.enable_depth_peeling()
            # peeling draws nothing into a multisampled window (Qt's): it must be off
            self.plotter.render_window.SetMultiSamples(0)
        if old is not None:
            actor.SetPosition(old.GetPosition())
            actor.SetOrientation(old.GetOrientation())
            if old.GetUserMatrix() is not None:  # where it was moved to
                actor.SetUserMatrix(old.GetUserMatrix())
            self.plotter.remove_actor(old, render=False)
        self._place()
        self._apply_uniforms()  # VTK declares custom uniforms only when it compiles
        self.plotter.add_actor(actor, reset_camera=False, name=None, render=False)

    def _build(self, layout: SlotLayout, path: str) -> SHProgram:
        """A program for ``layout`` on ``path``, its slots filled from the bake."""
        slots = layout.zeros(self.bake.n_points)
        if self._materials:
            layout.write_mirror(slots, self.bake.normals, self._vertex_materials())
        if self.keyframes is None:
            bake = self.bake
            layout.write_set(slots, 0, bake.transfer, bake.ao, bake.bent_normal)
        else:
            self._bracket = self._write_keyframes(layout, slots)
        return SHProgram(
            self.bake,
            slots,
            layout,
            path,
            texture_width(self.limits),
            len(self._lamps),
            self.response,
            self._mirror_env,
            self._neighbour_view_rows(),
        )

    def _write_keyframes(self, layout: SlotLayout, slots: np.ndarray) -> tuple[int, int]:
        """Both keyframes around the pose into ``slots``; returns their indices."""
        kf = self.keyframes
        i, j, _ = kf.bracket(self._pose)
        layout.write_set(slots, 0, kf.transfer[i], kf.ao[i], kf.bent[i])
        layout.write_set(slots, layout.second_set, kf.transfer[j], kf.ao[j], kf.bent[j])
        return i, j

    def _apply_uniforms(self) -> None:
        """Every uniform from the shown state, the light and the rotation."""
        state, lmax, program = self.shown, self.lmax, self._program
        parsed = state.parsed
        u = program.uniforms
        mask = coefficient_mask(parsed, lmax)[:, None]
        local = self.local_light() * mask
        u.SetUniform1fv("shvisLight", 3 * self.n, local.astype(np.float32).ravel().tolist())
        u.SetUniform1fv("shvisZonal", lmax + 1, _bent_band_weights(lmax).tolist())
        program.show_variant(shading_variant(state))
        u.SetUniformf("shvisAoExponent", state.ao_factor_exponent())
        u.SetUniformf("shvisScale", state.sh_scale)
        u.SetUniform3f("shvisAlbedo", list(state.albedo))
        tonemap_uniforms(u, state)
        self.signed_top = (
            signed_scale_top(shade_display(self.baked, self.object_light(), state))
            if parsed.signed
            else 1.0
        )
        u.SetUniformf("shvisSignedStops", signed_stops(self.signed_top))
        self._set_env_uniforms()
        if program.n_lamps:  # the shader weighs the vertices itself: no per-vertex work here
            self._set_lamp_uniforms(mask)
        if self.keyframes is not None:
            self._set_blend()
        if program.layout.n_lights:
            self._set_light_uniforms(parsed.with_lights)
        self.response.show(state.response)
        self._show_cpu(parsed.kind in CPU_KINDS)

    def _set_lamp_uniforms(self, mask: np.ndarray) -> None:
        """Each lamp's masked SH (n, 3) at the mesh centre, its position, its distance^2."""
        u = self._program.uniforms
        seen = self._lamps_in_object_frame()
        sh = np.concatenate([lamp.sh_at(o[None], self.lmax)[0] * mask for lamp, o in seen])
        positions = np.concatenate([lamp.position for lamp, _ in seen])
        dist2 = [float((lamp.position - o) @ (lamp.position - o)) for lamp, o in seen]
        count = len(seen)
        u.SetUniform1fv("shvisLocal", 3 * self.n * count, sh.astype(np.float32).ravel().tolist())
        u.SetUniform1fv("shvisLocalPos", 3 * count, positions.astype(np.float32).tolist())
        u.SetUniform1fv("shvisLocalOriginDist2", count, dist2)
        u.SetUniformf("shvisLocalStrength", self._lamp_strength)

    def _set_blend(self) -> None:
        """The keyframes around the pose in the slots (re-uploaded on a crossing), the blend."""
        program = self._program
        i, j, t = self.keyframes.bracket(self._pose)
        if (i, j) != self._bracket:
            self._bracket = self._write_keyframes(program.layout, program.slots)
            program.upload(0, program.layout.n_slots)
        program.uniforms.SetUniformf("shvisBlend", t)

    def _set_light_uniforms(self, direct_on: bool) -> None:
        """The lights' direct irradiance (vertex data, RGB) and whether it is shown.

        The three direct slots hold ``sum_k E_kc C_kc`` per channel ``c``
        (:func:`~shvis.bake.light_visibility.light_irradiance`), and the shader's per-slot
        radiance is ``1 / pi`` on that slot's own channel: however many lights there are,
        however their colour varies over their texels, three slots carry them.
        """
        u = self._program.uniforms
        direct = light_irradiance(self.local_lights(), self.visibility())
        self._program.upload_visibility(direct)
        radiance = np.eye(DIRECT_SLOTS, dtype=np.float32) / np.pi
        u.SetUniform1fv("shvisLightRadiance", radiance.size, radiance.ravel().tolist())
        u.SetUniformi("shvisDirectOn", int(direct_on))

    def _set_env_uniforms(self) -> None:
        """The rows of ``O^T R_obj`` and of ``R_obj``.

        They take object directions into the mirrored map, and into the world (for the
        neighbours' map).
        """
        if not self._materials:
            return
        u = self._program.uniforms
        to_image = self._mirror_env.orientation.T @ self._rotation
        for name, row in zip(("shvisEnvX", "shvisEnvY", "shvisEnvZ"), to_image, strict=True):
            u.SetUniform3f(name, row.tolist())
        for name, row in zip(
            ("shvisWorldX", "shvisWorldY", "shvisWorldZ"), self._rotation, strict=True
        ):
            u.SetUniform3f(name, row.tolist())

    def _neighbour_view_rows(self) -> np.ndarray:
        """The neighbours' map as texture rows (bottom-up); nothing seen: one clear texel."""
        if self._neighbour_view is None:
            return np.zeros((1, 2, 4), np.float32)
        return self._neighbour_view[::-1]

    def _mirror(self) -> Mirror | None:
        """The CPU reference's mirror layer, object frame (the camera as it is now)."""
        if not self._materials:
            return None
        eye = self._rotation.T @ (np.asarray(self.plotter.camera.position) - self.translation)
        near = None
        if self._neighbour_view is not None:
            near = neighbour_layers(self._neighbour_view, self._rotation.T)
        return Mirror(
            self._mirror_env.rotated(self._rotation.T), eye, self._vertex_materials(), near
        )

    def _vertex_materials(self) -> np.ndarray:
        """Each vertex's (f0, specular weight, transmission) (N, 3) from its part."""
        return part_materials(self.bake.part_ids, self._materials)

    def _cpu_picture(self) -> np.ndarray:
        """The CPU actor's colours (N, 3 or 4) uint8: the CPU reference or the error view.

        With glass parts, a fourth column: the opacity the shader gives them.
        """
        if self.shown.parsed.kind == "error":
            errors = self.errors()
            self.error_top = error_scale_top(errors)
            return error_picture(errors, self.error_top, self.below_noise())
        lit, state = self.object_light(), self.shown.replace(mode="sh_ao")
        ringing = self.shown.parsed.kind == "ringing"
        return reference_picture(self.baked, lit, state, self.has_glass, ringing)

    def _show_cpu(self, on: bool) -> None:
        """The CPU actor in the program's place (``on``) or hidden; both follow visibility."""
        if on and self._cpu is None:
            self._cpu = CpuActor(self.plotter, self.baked, self._cpu_picture())
        elif on:
            self._cpu.show(self._cpu_picture())
        if self._cpu is not None:
            self._cpu.follow(self.actor, self._visible and on)
        self.actor.SetVisibility(self._visible and not on)


def _check_reference(reference: ReferenceIrradiance | None, n_points: int) -> None:
    """Raise unless ``reference`` is there and covers the ``n_points`` vertices."""
    if reference is None:
        raise ValueError("the error view needs a reference: set one first")
    if len(reference.vertices) != n_points:
        raise ValueError(
            f"the reference covers {len(reference.vertices)} vertices, the mesh has {n_points}"
        )


def _check_lamps(lamps) -> tuple[NearLight, ...]:
    lamps = tuple(lamps)
    for lamp in lamps:
        if not isinstance(lamp, NearLight):
            raise ValueError(f"a lamp must be a SphereLight or RectLight, got {lamp!r}")
    return lamps


def _check_lights(lights) -> tuple[DirectionalLight, ...]:
    lights = tuple(lights)
    if len(lights) > MAX_LIGHTS:
        raise ValueError(f"at most {MAX_LIGHTS} extracted lights per mesh, got {len(lights)}")
    for light in lights:
        if not isinstance(light, DirectionalLight):
            raise ValueError(f"lights must be DirectionalLight values, got {light!r}")
    return lights


def _bent_band_weights(lmax: int) -> np.ndarray:
    """``(1/pi) sqrt(4 pi / (2l+1)) z_l`` per band: the shader's ``shvisZonal``."""
    zh = clamped_cosine_zh(lmax)
    bands = np.arange(lmax + 1)
    return np.sqrt(4 * np.pi / (2 * bands + 1)) * zh / np.pi


#: Vertex slots of the lights' direct term: its R, G and B irradiance.
DIRECT_SLOTS = 3


def _direct_slots(lights: Sequence[DirectionalLight]) -> int:
    """Direct-term slots a mesh lit by ``lights`` needs: RGB with any light, else none."""
    return DIRECT_SLOTS if lights else 0
