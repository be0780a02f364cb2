"""SH-lit actors: baked transfer as vertex attributes, the dot product in GLSL.

:func:`add_sh_mesh` builds a ``vtkOpenGLPolyDataMapper`` (PyVista's ``add_mesh`` mapper
cannot map vertex attributes), maps the transfer vector, AO and the bent normal as vec4
point-data arrays ``shvis_c<k>`` (one array per vec4 chunk: a single 16-component array
read as a ``mat4`` renders garbage silently) or a float texture above lmax 6, adds the
shader replacements of ``shaders/`` and returns an :class:`SHMeshController`.

The controller shows one :class:`~shvis.shading.display.DisplayState`, applied whole by
:meth:`SHMeshController.update`. Every number in it is a uniform (no recompile); the
branches it takes -- mode kind, signed view, AO power, tone operator, encoding, response --
are compiled in as constants (:mod:`shvis.render.variant`), one program per variant,
kept by VTK's shader cache. An lmax change builds the program for the new coefficient
count and then applies the same state, so nothing else changes with it.

Lights taken out of the map (:class:`~shvis.lighting.DirectionalLight`, world frame) add
their shadowed direct term (``shaders/sh_lights_impl.glsl``): one cosine-visibility slot
per light after the bent normal, traced by Embree
(:class:`~shvis.bake.light_visibility.LightShadows`)
whenever a light's direction in the object frame changes, and uploaded with the vertex data.
The number of lights is part of the program (like lmax); their irradiance is a uniform.

Keyframed bakes (:class:`~shvis.bake.keyframes.KeyframeBake`: a part moving on a hinge)
upload the two keyframes around the pose as two slot sets and blend them in the shader by
the uniform ``shvisBlend`` (``shaders/sh_blend_impl.glsl``); :meth:`SHMeshController.set_pose`
moves the part's points, sets the blend and re-uploads the sets only when the pose crosses
a keyframe. The CPU reference interpolates the same keyframes in numpy
(:meth:`~shvis.bake.keyframes.KeyframeBake.at`).

Near lamps (:class:`~shvis.lighting.local.SphereLight` or ``RectLight``, world frame, up to
:data:`MAX_LAMPS`) add the thesis' distance-weighted SH term each
(``shaders/sh_local_impl.glsl``): a lamp's SH seen from the mesh's centre, weighted per
vertex in the shader by ``(|c - o|^2 / |c - p|^2)^s``. The lamp count is part of the
program; where they are is uniforms.

Mirror parts (:class:`~shvis.lighting.reflection.Material` by ``part_id``,
:meth:`SHMeshController.set_reflections`) carry their normal, ``f0`` and specular weight
as five more slots and blend in the environment looked up along the reflected ray, by a
Schlick Fresnel term (``shaders/sh_reflect_*.glsl``); the CPU reference does the same.

Frames: the transfer lives in the mesh's object frame. With the object turned by
``R_obj`` (the actor's orientation) the light it needs is ``L' = rotate(L, R_obj^T)``
where ``L`` are world-frame light coefficients (``Environment.project`` already includes
the environment's orientation).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pyvista as pv
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkRenderingCore import vtkActor, vtkTexture
from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLPolyDataMapper

from shvis.accuracy.error import error_colors, error_scale_top, relative_error
from shvis.accuracy.reference import ReferenceIrradiance
from shvis.bake.baked import BakedMesh
from shvis.bake.keyframes import KeyframeBake
from shvis.bake.light_visibility import LightShadows
from shvis.lighting.environment import Environment
from shvis.lighting.lights import DirectionalLight
from shvis.lighting.local import LocalLighting, NearLight, RectLight, local_lighting
from shvis.lighting.reflection import Material, part_materials
from shvis.lighting.tonemap import (
    RESPONSE_LUT_SIZE,
    SRGB,
    CameraResponse,
    tonemap,
)
from shvis.render.gl import GLLimits, gl_limits
from shvis.render.shaders import (
    attribute_gather,
    attribute_inputs,
    dot_product,
    render_shader,
    texture_gather,
    texture_inputs,
    tonemap_library,
)
from shvis.render.textures import float_texture, latlong_texture
from shvis.render.variant import ShadingVariant, shading_variant
from shvis.sh import rotate, rotation_blocks
from shvis.sh.conventions import check_coeffs, check_rotation, lmax_of
from shvis.sh.zonal import clamped_cosine_zh
from shvis.shading.display import CPU_KINDS, DisplayState, coefficient_mask
from shvis.shading.shade import (
    Mirror,
    ObjectLight,
    display_colors,
    display_opacity,
    model_irradiance,
    neighbour_layers,
)

PATHS = ("auto", "attributes", "texture")

#: Slots per vertex beside the n transfer coefficients: AO and the bent normal (3).
EXTRA_SLOTS = 4

#: Vertex uniform components kept free for VTK's own uniforms (matrices, ids, ...).
RESERVED_UNIFORM_COMPONENTS = 256

#: Row length of the coefficient texture (at most the context's texture size).
TEXTURE_WIDTH = 8192


class SHWarning(UserWarning):
    """A requested band limit was clamped to what the bake or the light provides."""


#: Slots of a mirror part's vertex: the normal (3), f0, the specular weight, transmission.
MIRROR_SLOTS = 6

#: Extracted lights one program takes at most.
MAX_LIGHTS = 16
#: Near lamps one program takes at most.
MAX_LAMPS = 8


def n_chunks_for(lmax: int, n_lights: int = 0) -> int:
    """vec4 chunks per vertex: transfer, AO, bent normal, one cosine visibility per light."""
    return -(-((lmax + 1) ** 2 + EXTRA_SLOTS + n_lights) // 4)


def uniform_components(lmax: int, n_lights: int = 0, lamps: int = 0) -> int:
    """Vertex uniform components the SH program needs (light, band weights, lights, lamps)."""
    n = (lmax + 1) ** 2
    lamp_components = (3 * n + 4) * lamps + 1 if lamps else 0
    return 3 * n + (lmax + 1) + 3 * n_lights + lamp_components + RESERVED_UNIFORM_COMPONENTS


def max_gpu_lmax(limits: GLLimits) -> int:
    """The largest lmax whose uniforms fit ``limits``."""
    lmax = 0
    while uniform_components(lmax + 1) <= limits.vertex_uniform_components:
        lmax += 1
    return lmax


def check_gpu_fit(
    lmax: int,
    n_points: int,
    limits: GLLimits,
    path: str,
    n_lights: int = 0,
    extra_slots: int = 0,
    lamps: int = 0,
) -> str:
    """The path (``"attributes"`` or ``"texture"``) lmax takes here.

    ``n_lights`` extracted lights and ``extra_slots`` (a second keyframe, mirror
    materials) add to the vertex data; ``lamps`` near lamps to the uniforms.

    Raises ``ValueError`` saying why this context cannot show it, with the estimate and
    the limit.
    """
    if path not in PATHS:
        raise ValueError(f"path must be one of {', '.join(PATHS)}, got {path!r}")
    if not 0 <= n_lights <= MAX_LIGHTS:
        raise ValueError(f"at most {MAX_LIGHTS} extracted lights per mesh, got {n_lights}")
    if not 0 <= lamps <= MAX_LAMPS:
        raise ValueError(f"at most {MAX_LAMPS} near lamps per mesh, got {lamps}")
    n = (lmax + 1) ** 2
    need = uniform_components(lmax, n_lights, lamps)
    if need > limits.vertex_uniform_components:
        raise ValueError(
            f"lmax {lmax} needs {n} coefficients per vertex and {need} vertex uniform "
            f"components; this OpenGL context has {limits.vertex_uniform_components} "
            f"(lmax <= {max_gpu_lmax(limits)} here)"
        )
    chunks = n_chunks_for(lmax, n_lights + extra_slots)
    max_attr = limits.vertex_attribs - 2  # position and normal
    if path == "auto":
        path = "attributes" if chunks <= max_attr else "texture"
    if path == "attributes" and chunks > max_attr:
        raise ValueError(
            f"lmax {lmax} needs {chunks} vec4 attributes; at most {max_attr} fit "
            f"(lmax <= 6 with {limits.vertex_attribs} attributes): use path='texture'"
        )
    if path == "texture":
        width = min(TEXTURE_WIDTH, limits.texture_size)
        rows = -(-n_points * chunks // width)
        if rows > limits.texture_size:
            raise ValueError(
                f"lmax {lmax} on {n_points} vertices needs {n_points * chunks} texels; a "
                f"{width} x {limits.texture_size} texture holds {width * limits.texture_size}"
            )
    return path


def coefficient_texture(slots: np.ndarray, width: int = TEXTURE_WIDTH) -> vtkTexture:
    """A float RGBA texture of per-vertex vec4 chunks, row-wrapped at ``width``.

    Texel ``v * k_chunks + k`` holds chunk ``k`` of vertex ``v``; no interpolation, no
    mipmaps, scalars passed as they are (``SetColorModeToDirectScalars``).
    """
    texels = slots.reshape(-1, 4)
    height = -(-len(texels) // width)
    data = np.zeros((height * width, 4), dtype=np.float32)
    data[: len(texels)] = texels
    return float_texture(data.reshape(height, width, 4))


def response_lut_rows(response: CameraResponse | None) -> np.ndarray:
    """The (1, RESPONSE_LUT_SIZE, 3) rows of the response LUT texture (zeros: none)."""
    if response is None:
        return np.zeros((1, RESPONSE_LUT_SIZE, 3), dtype=np.float32)
    return response.lut()[None].astype(np.float32)


def tonemap_uniforms(uniforms, state: DisplayState) -> None:
    """Set the tonemap uniforms of ``shaders/tonemap.glsl`` for ``state``.

    The numbers only: the operator, the encoding and the response are constants of the
    program (:func:`shvis.render.variant.tone_variant`).
    """
    uniforms.SetUniformf("shvisExposure", state.exposure)
    uniforms.SetUniformf("shvisGamma", 1.0 if state.gamma == SRGB else float(state.gamma))


class ResponseTexture:
    """The response LUT as a texture whose data changes without a recompile."""

    def __init__(self) -> None:
        self.texture = float_texture(response_lut_rows(None))
        self._shown: CameraResponse | None = None

    def show(self, response: CameraResponse | None) -> None:
        """Upload ``response``'s LUT (only when it is another curve)."""
        if response is self._shown:
            return
        fresh = float_texture(response_lut_rows(response))
        self.texture.SetInputData(fresh.GetInput())
        self.texture.Modified()
        self._shown = response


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
    ) -> None:
        self.keyframes = keyframes
        self._lamps, self._lamp_strength = _check_lamps(lamps), float(lamp_strength)
        self._mirror_env: Environment | None = None
        self._materials: dict[int, Material] = {}
        self._pose = float(pose)
        if keyframes is not None:
            baked = keyframes.at(self._pose)
        transfer = BakedMesh.from_polydata(baked).transfer
        self.plotter = plotter
        self.baked = baked
        self.bake_mode = BakedMesh.from_polydata(baked).mode
        self.baked_lmax = lmax_of(transfer.shape[1])
        self.path_request = path
        self._light_world = check_coeffs(light).astype(np.float64)
        self._neighbour_light: np.ndarray | None = None
        self._neighbour_view: np.ndarray | None = None
        self._visible = True
        self._rotation = np.eye(3)
        self._lights_world = _check_lights(lights)
        self.shadows = LightShadows(baked)
        self._visibility = np.zeros((baked.n_points, 0))
        self._shown_visibility: np.ndarray | None = None
        self._reference = reference
        self.error_top = 0.0  # top of the error mode's colour scale (fraction)
        self.limits = gl_limits(plotter)
        self.response = ResponseTexture()
        state = state or DisplayState(lmax=min(self.baked_lmax, self.light_lmax))
        self.state = state
        self.shown = self._resolve(state)
        self.actor = None
        self._cpu_actor = None
        self._install(self.shown.lmax)

    # ------------------------------------------------------------------ queries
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
        return self._built_lmax

    @property
    def n(self) -> int:
        """Coefficients shown."""
        return (self.lmax + 1) ** 2

    @property
    def mode(self) -> str:
        """Display mode shown."""
        return self.shown.mode

    @property
    def rotation(self) -> np.ndarray:
        """The object's rotation (object -> world), as the light was last rotated for."""
        return self._rotation.copy()

    @property
    def vertex_uniforms(self):
        """VTK's custom vertex uniforms of this actor (for inspection and tests)."""
        return self.actor.GetShaderProperty().GetVertexCustomUniforms()

    @property
    def cpu_actor(self):
        """The ``cpu_reference`` actor (None until that mode was shown)."""
        return self._cpu_actor

    def actors(self) -> list:
        """Every VTK actor of this mesh in the plotter."""
        return [a for a in (self.actor, self._cpu_actor) if a is not None]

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

    def visibility(self) -> np.ndarray:
        """(N, K) visible fraction of each light from each vertex, object frame as shown."""
        if self._lights_world:
            self._visibility = self.shadows.visibility(self.local_lights())
        else:
            self._visibility = np.zeros((self.baked.n_points, 0))
        return self._visibility

    def cpu_colors(self) -> np.ndarray:
        """Per-vertex ``sh_ao`` colours (N, 3) uint8 of the CPU reference, current inputs."""
        return display_colors(self.baked, self.object_light(), self.shown.replace(mode="sh_ao"))

    def model_irradiance(self) -> np.ndarray:
        """Irradiance (N, 3) of the shown model (``sh_ao``: SH, AO rule, lights), CPU."""
        return model_irradiance(self.baked, self.object_light(), self.shown)

    def object_light(self) -> ObjectLight:
        """All that lights this mesh, in its object frame, as shown (for the CPU path)."""
        return ObjectLight(
            self.local_light(),
            self.local_lights(),
            self.visibility(),
            self.local_lightings(),
            self._mirror(),
        )

    def errors(self) -> np.ndarray:
        """Per-vertex relative error (N,) of :meth:`model_irradiance` against the reference.

        See :func:`shvis.accuracy.error.relative_error`; raises without a reference.
        """
        if self._reference is None:
            raise ValueError("the error view needs a reference: set_reference() first")
        return relative_error(self.model_irradiance(), self._reference)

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
        rebuild = shown.lmax != self.lmax or len(new_lights) != self._built_lights
        if rebuild:
            check_gpu_fit(
                shown.lmax,
                self.baked.n_points,
                self.limits,
                self.path_request,
                len(new_lights),
                self._extra_slots(shown.lmax),
                lamps=len(self._lamps),
            )
        if shown.parsed.kind == "error":
            if new_reference is None:
                raise ValueError("the error view needs a reference: set one first")
            if len(new_reference.vertices) != self.baked.n_points:
                raise ValueError(
                    f"the reference covers {len(new_reference.vertices)} vertices, the mesh "
                    f"has {self.baked.n_points}"
                )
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
        return part_materials(BakedMesh.from_polydata(self.baked).part_ids, self._materials)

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
            check_gpu_fit(
                self.lmax, self.baked.n_points, self.limits, self.path_request,
                len(self._lights_world), self._extra_slots(self.lmax), lamps=len(lamps),
            )  # fmt: skip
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
        self.baked = self.keyframes.at(self._pose)
        self._poly.points = np.asarray(self.baked.points)
        if self._cpu_actor is not None:
            self._cpu_mesh.points = np.asarray(self.baked.points)
        if self._lights_world:  # the geometry moved: the lights' shadows with it
            self.shadows.close()
            self.shadows = LightShadows(self.baked)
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
            image = self._neighbour_texture.GetInput()
            rows = np.ascontiguousarray(self._neighbour_view_rows())
            h, w, c = rows.shape
            image.SetDimensions(w, h, 1)
            image.GetPointData().SetScalars(numpy_to_vtk(rows.reshape(-1, c), deep=True))
            image.Modified()
        self._show_cpu(self.shown.parsed.kind in CPU_KINDS)
        if render:
            self.plotter.render()

    @property
    def has_mirrors(self) -> bool:
        """Whether some part has a mirror layer."""
        return bool(self._materials)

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
        self.actor = self._cpu_actor = None
        self.shadows.close()

    # ------------------------------------------------------------------ internals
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

    def _install(self, lmax: int) -> None:
        """Build the program for ``lmax`` and swap it in for the old actor."""
        n_lights = len(self._lights_world)
        path = check_gpu_fit(
            lmax,
            self.baked.n_points,
            self.limits,
            self.path_request,
            n_lights,
            self._extra_slots(lmax),
            lamps=len(self._lamps),
        )
        old = self.actor
        actor = self._build(lmax, path, n_lights)
        self._built_lmax, self._built_lights, self.path = lmax, n_lights, path
        self._built_lamps = len(self._lamps)
        self.actor = actor
        if old is not None:
            actor.SetPosition(old.GetPosition())
            actor.SetOrientation(old.GetOrientation())
            if old.GetUserMatrix() is not None:  # where it was moved to
                actor.SetUserMatrix(old.GetUserMatrix())
            self.plotter.remove_actor(old, render=False)
        self._place()
        self._apply_uniforms()  # VTK declares custom uniforms only when it compiles
        self.plotter.add_actor(actor, reset_camera=False, name=None, render=False)

    def _blended(self, lmax: int) -> int:
        """Slots of the second keyframe (0 without keyframes)."""
        return (lmax + 1) ** 2 + EXTRA_SLOTS if self.keyframes is not None else 0

    def _extra_slots(self, lmax: int) -> int:
        """Slots beyond T, AO, bent and the lights: a second keyframe, mirror materials."""
        return self._blended(lmax) + (MIRROR_SLOTS if self._materials else 0)

    def _build(self, lmax: int, path: str, n_lights: int) -> vtkActor:
        n = (lmax + 1) ** 2
        blended = self._blended(lmax)
        chunks = n_chunks_for(lmax, n_lights + self._extra_slots(lmax))
        slots = np.zeros((self.baked.n_points, chunks * 4), dtype=np.float32)
        self._slots, self._first_light_slot = slots, n + EXTRA_SLOTS
        self._second_set = n + EXTRA_SLOTS + n_lights  # keyframe j's T, AO, bent
        mirror_slot = self._second_set + blended  # normal, f0, specular
        if self._materials:
            normals = np.asarray(self.baked.point_data["Normals"], dtype=np.float32)
            slots[:, mirror_slot : mirror_slot + 3] = normals
            slots[:, mirror_slot + 3 : mirror_slot + 6] = self._vertex_materials()
        if self.keyframes is None:
            self._write_set(
                0,
                BakedMesh.from_polydata(self.baked).transfer,
                BakedMesh.from_polydata(self.baked).ao,
                BakedMesh.from_polydata(self.baked).bent_normal,
            )
        else:
            self._bracket = self._write_keyframes(n)
        self._shown_visibility = None  # uploaded by _apply_uniforms
        poly = pv.PolyData(self.baked.points, self.baked.faces)
        poly.point_data["Normals"] = np.asarray(self.baked.point_data["Normals"], np.float32)
        mapper = vtkOpenGLPolyDataMapper()
        mapper.SetInputData(poly)
        mapper.ScalarVisibilityOff()
        actor = vtkActor()
        actor.SetMapper(mapper)
        if path == "attributes":
            for k in range(chunks):
                poly.point_data[f"shvis_c{k}"] = np.ascontiguousarray(slots[:, 4 * k : 4 * k + 4])
                mapper.MapDataArrayToVertexAttribute(
                    f"shvisC{k}", f"shvis_c{k}", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
                )
            inputs, gather = attribute_inputs(chunks), attribute_gather(4 * chunks)
        else:
            width = min(TEXTURE_WIDTH, self.limits.texture_size)
            poly.point_data["shvis_vertex_id"] = np.arange(poly.n_points, dtype=np.float32)
            mapper.MapDataArrayToVertexAttribute(
                "shvisVertexId", "shvis_vertex_id", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
            )
            self._texture = coefficient_texture(slots, width)
            actor.GetProperty().SetTexture("shvisCoeffTex", self._texture)
            inputs, gather = texture_inputs(), texture_gather(chunks, width)
        actor.GetProperty().SetTexture("shvisResponseTex", self.response.texture)
        if self._materials:
            self._env_texture = latlong_texture(self._mirror_env)
            actor.GetProperty().SetTexture("shvisEnvTex", self._env_texture)
            self._neighbour_texture = float_texture(
                self._neighbour_view_rows(), interpolate=True, repeat=True
            )
            actor.GetProperty().SetTexture("shvisNeighbourTex", self._neighbour_texture)
        if self.has_glass:  # alpha per vertex: the translucent pass, sorted by peeling
            actor.ForceTranslucentOn()
            self.plotter.enable_depth_peeling()
            # peeling draws nothing into a multisampled window (Qt's): it must be off
            self.plotter.render_window.SetMultiSamples(0)
        sp = actor.GetShaderProperty()
        self._vertex_dec = {
            "inputs": inputs,
            "tonemap": tonemap_library(),
            "lmax": str(lmax),
            "reflect_dec": render_shader("sh_reflect_dec.glsl") if self._materials else "",
        }
        self._variant = None  # compiled in by _apply_uniforms (_show_variant)
        sp.AddVertexShaderReplacement(
            "//VTK::Color::Impl",
            True,
            render_shader(
                "sh_vertex_impl.glsl",
                n_slots=str(4 * chunks),
                n_coeffs=str(n),
                gather=gather,
                dot=dot_product(n),
                lights=render_shader(
                    "sh_lights_impl.glsl", n_lights=str(n_lights), first_slot=str(n + EXTRA_SLOTS)
                )
                if n_lights
                else "",
                blend=render_shader(
                    "sh_blend_impl.glsl", n_blend=str(blended), second=str(self._second_set)
                )
                if blended
                else "",
                local=render_shader(
                    "sh_local_impl.glsl", n_coeffs=str(n), n_lamps=str(len(self._lamps))
                )
                if self._lamps
                else "",
                reflect=render_shader("sh_reflect_impl.glsl", slot=str(mirror_slot))
                if self._materials
                else "",
            ),
            False,
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Color::Dec", True, render_shader("sh_fragment_dec.glsl"), False
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Light::Impl", True, render_shader("sh_fragment_impl.glsl"), False
        )
        self._poly = poly
        return actor

    def _apply_uniforms(self) -> None:
        """Every uniform from the shown state, the light and the rotation."""
        state, lmax = self.shown, self.lmax
        parsed = state.parsed
        u = self.vertex_uniforms
        local = self.local_light() * coefficient_mask(parsed, lmax)[:, None]
        u.SetUniform1fv("shvisLight", 3 * self.n, local.astype(np.float32).ravel().tolist())
        u.SetUniform1fv("shvisZonal", lmax + 1, _bent_band_weights(lmax).tolist())
        self._show_variant(shading_variant(state))
        u.SetUniformf("shvisAoExponent", state.ao_factor_exponent())
        u.SetUniformf("shvisScale", state.sh_scale)
        u.SetUniform3f("shvisAlbedo", list(state.albedo))
        tonemap_uniforms(u, state)
        self._set_env_uniforms()
        if self._built_lamps:  # the shader weighs the vertices itself: no per-vertex work here
            seen = self._lamps_in_object_frame()
            mask = coefficient_mask(parsed, lmax)[:, None]
            sh = np.concatenate([lamp.sh_at(o[None], lmax)[0] * mask for lamp, o in seen])
            positions = np.concatenate([lamp.position for lamp, _ in seen])
            dist2 = [float((lamp.position - o) @ (lamp.position - o)) for lamp, o in seen]
            count = len(seen)
            u.SetUniform1fv(
                "shvisLocal", 3 * self.n * count, sh.astype(np.float32).ravel().tolist()
            )
            u.SetUniform1fv("shvisLocalPos", 3 * count, positions.astype(np.float32).tolist())
            u.SetUniform1fv("shvisLocalOriginDist2", count, dist2)
            u.SetUniformf("shvisLocalStrength", self._lamp_strength)
        if self.keyframes is not None:
            i, j, t = self.keyframes.bracket(self._pose)
            if (i, j) != self._bracket:
                self._bracket = self._write_keyframes(self.n)
                self._upload_slots(0, self._slots.shape[1])
            u.SetUniformf("shvisBlend", t)
        if self._built_lights:
            self._upload_visibility(self.visibility())
            local = self.local_lights()
            radiance = np.array([light.irradiance / np.pi for light in local], dtype=np.float32)
            u.SetUniform1fv("shvisLightRadiance", 3 * len(local), radiance.ravel().tolist())
            u.SetUniformi("shvisDirectOn", int(parsed.with_lights))
        self.response.show(state.response)
        self._show_cpu(parsed.kind in CPU_KINDS)

    def _show_variant(self, variant: ShadingVariant) -> None:
        """Compile ``variant``'s constants into the program (only when it is another one)."""
        if variant == self._variant:
            return
        sp = self.actor.GetShaderProperty()
        sp.ClearVertexShaderReplacement("//VTK::Color::Dec", True)
        sp.AddVertexShaderReplacement(
            "//VTK::Color::Dec",
            True,
            render_shader("sh_vertex_dec.glsl", variant=variant.glsl(), **self._vertex_dec),
            False,
        )
        self._variant = variant

    @property
    def variant(self) -> ShadingVariant:
        """The branches compiled into the shown program (:mod:`shvis.render.variant`)."""
        return self._variant

    def _write_set(self, first: int, transfer, ao, bent) -> None:
        """Write one set of T, AO and bent normal into the slots from slot ``first``."""
        n = self._first_light_slot - EXTRA_SLOTS
        slots = self._slots
        slots[:, first : first + n] = np.asarray(transfer, np.float32).reshape(len(slots), -1)[
            :, :n
        ]
        slots[:, first + n] = np.asarray(ao, dtype=np.float32)
        slots[:, first + n + 1 : first + n + 4] = np.asarray(bent, np.float32)

    def _write_keyframes(self, n: int) -> tuple[int, int]:
        """Both keyframes around the pose into the slots; returns their indices."""
        kf = self.keyframes
        i, j, _ = kf.bracket(self._pose)
        self._write_set(0, kf.transfer[i], kf.ao[i], kf.bent[i])
        self._write_set(self._second_set, kf.transfer[j], kf.ao[j], kf.bent[j])
        return i, j

    def _set_env_uniforms(self) -> None:
        """The rows of ``O^T R_obj`` and of ``R_obj``.

        They take object directions into the mirrored map, and into the world (for the
        neighbours' map).
        """
        if not self._materials:
            return
        u = self.vertex_uniforms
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

    def _upload_visibility(self, visibility: np.ndarray) -> None:
        """Write the lights' visibility into the vertex data (only when it changed)."""
        if self._shown_visibility is not None and np.array_equal(
            visibility, self._shown_visibility
        ):
            return
        first, k = self._first_light_slot, visibility.shape[1]
        self._slots[:, first : first + k] = visibility
        self._upload_slots(first, k)
        self._shown_visibility = visibility.copy()

    def _upload_slots(self, first: int, count: int) -> None:
        """Send slots ``first .. first + count - 1`` of every vertex to the GPU."""
        if self.path == "attributes":
            for chunk in range(first // 4, (first + count - 1) // 4 + 1):
                self._poly.point_data[f"shvis_c{chunk}"] = np.ascontiguousarray(
                    self._slots[:, 4 * chunk : 4 * chunk + 4]
                )
            self._poly.Modified()
        else:
            width = min(TEXTURE_WIDTH, self.limits.texture_size)
            fresh = coefficient_texture(self._slots, width)
            self._texture.SetInputData(fresh.GetInput())
            self._texture.Modified()

    def _cpu_picture(self) -> np.ndarray:
        """The CPU actor's colours (N, 3 or 4) uint8: the CPU reference or the error view.

        With glass parts, a fourth column: the opacity the shader gives them.
        """
        if self.shown.parsed.kind == "error":
            errors = self.errors()
            self.error_top = error_scale_top(errors)
            return np.round(255 * error_colors(errors, self.error_top)).astype(np.uint8)
        lit, state = self.object_light(), self.shown.replace(mode="sh_ao")
        colors = display_colors(self.baked, lit, state)  # what cpu_colors() shows
        if not self.has_glass:
            return colors
        alpha = display_opacity(lit, self.baked, state)
        return np.column_stack([colors, np.round(255 * alpha).astype(np.uint8)])

    def clear_faces(self) -> np.ndarray:
        """Faces (F,) of glass parts (transmission > 0): what the neighbours see through."""
        clear = [p for p, m in self._materials.items() if m.transmission > 0]
        first = np.asarray(self.baked.regular_faces)[:, 0]  # parts never share points
        return np.isin(BakedMesh.from_polydata(self.baked).part_ids[first], clear)

    @property
    def has_glass(self) -> bool:
        """Whether some part lets light through (drawn translucent, with depth peeling)."""
        return any(m.transmission > 0 for m in self._materials.values())

    def _show_cpu(self, on: bool) -> None:
        if on and self._cpu_actor is None:
            mesh = pv.PolyData(self.baked.points, self.baked.faces)
            mesh.point_data["shvis_rgb"] = self._cpu_picture()
            self._cpu_mesh = mesh
            self._cpu_actor = self.plotter.add_mesh(
                mesh,
                scalars="shvis_rgb",
                rgb=True,
                lighting=False,
                show_scalar_bar=False,
                reset_camera=False,
            )
        elif on:
            self._cpu_mesh.point_data["shvis_rgb"] = self._cpu_picture()
        if self._cpu_actor is not None:
            self._cpu_actor.SetUserMatrix(self.actor.GetUserMatrix())
            self._cpu_actor.SetPosition(self.actor.GetPosition())
            self._cpu_actor.SetOrientation(self.actor.GetOrientation())
            self._cpu_actor.SetVisibility(self._visible and on)
        self.actor.SetVisibility(self._visible and not on)


def add_lamp_actor(plotter: pv.Plotter, lamp: NearLight, exposure: float):
    """The lamp drawn in its tonemapped colour (unlit): a sphere, or its rectangle."""
    shown = tonemap(lamp.radiance[None], exposure)[0]
    if isinstance(lamp, RectLight):
        shape = pv.PolyData(lamp.corners(), faces=[4, 0, 1, 2, 3])
    else:
        shape = pv.Sphere(radius=lamp.radius, center=lamp.position)
    return plotter.add_mesh(
        shape,
        color=tuple(float(c) for c in shown),
        lighting=False,
        reset_camera=False,
        pickable=True,  # the workbench's object mode drags it
        render=False,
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


def add_sh_mesh(
    plotter: pv.Plotter,
    baked: pv.PolyData,
    light: np.ndarray,
    lmax: int | None = None,
    path: str = "auto",
    lights: tuple[DirectionalLight, ...] = (),
    reference: ReferenceIrradiance | None = None,
    keyframes: KeyframeBake | None = None,
    lamps: Sequence[NearLight] = (),
    lamp_strength: float = 1.0,
    **display,
) -> SHMeshController:
    """Add a baked mesh lit by world-frame SH ``light`` (n^2, 3); returns its controller.

    ``lights``: extracted lights (world frame) whose shadowed direct term is added (the SH
    light is then the residual's: :func:`shvis.lighting.lights.extract_lights`);
    ``reference``: every vertex's ray-traced irradiance, for the ``error`` mode;
    ``keyframes``: a keyframed bake (``baked`` is then its pose 0 bake, e.g. ``at(0)``);
    ``lamps``: near sphere lights (world frame), distance-weighted at ``lamp_strength``.

    ``lmax`` defaults to the smaller of the bake's and the light's band limits (with an
    :class:`SHWarning` when they differ; a larger request is clamped with one). Other
    keyword arguments are :class:`~shvis.shading.display.DisplayState` fields: ``mode``,
    ``exposure`` (stops), ``operator``, ``gamma`` (``"srgb"`` or a power), ``response``,
    ``sh_scale``, ``ao_exponent`` (``"auto"`` or a number), ``albedo``.
    """
    baked_lmax = lmax_of(BakedMesh.from_polydata(baked).transfer.shape[1])
    light_lmax = lmax_of(check_coeffs(light).shape[0])
    limit = min(baked_lmax, light_lmax)
    if lmax is None:
        lmax = limit
        if baked_lmax != light_lmax:
            warnings.warn(
                f"bake has lmax {baked_lmax}, light lmax {light_lmax}: using {limit}",
                SHWarning,
                stacklevel=2,
            )
    elif lmax > limit:
        warnings.warn(
            f"lmax {lmax} clamped to {limit} (bake {baked_lmax}, light {light_lmax})",
            SHWarning,
            stacklevel=2,
        )
        lmax = limit
    state = DisplayState(lmax=lmax, **display)
    return SHMeshController(
        plotter, baked, light, state, path=path, lights=lights, reference=reference,
        keyframes=keyframes, lamps=lamps, lamp_strength=lamp_strength,
    )  # fmt: skip
