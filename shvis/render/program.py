"""The shader program of an SH actor: its vertex data, textures and shader replacements.

An :class:`SHProgram` is one ``vtkActor`` on a ``vtkOpenGLPolyDataMapper`` (PyVista's
``add_mesh`` mapper cannot map vertex attributes) whose shaders are VTK's with the
replacements of ``shaders/`` filled in for one :class:`SlotLayout`, one path and one lamp
count; anything else that changes is a uniform, a texture's data or a variant
(:mod:`shvis.render.variant`). It holds no light and no state: the controller
(:class:`~shvis.render.mesh_controller.SHMeshController`) sets the uniforms.

Vertex data: every vertex has a row of float32 *slots* (N, 4 * chunks), laid out by
:class:`SlotLayout` (units and counts: :mod:`shvis.render.gpu_budget`). The
``"attributes"`` path maps chunk ``k`` as the vec4 point-data array ``shvis_c<k>``
(attribute ``shvisC<k>``; one array per chunk: a single 16-component array read as a
``mat4`` renders garbage silently); the ``"texture"`` path stores texel
``v * chunks + k`` of a float RGBA texture, row-wrapped at the texture width, read by the
attribute ``shvisVertexId`` (:func:`coefficient_texture`).

Textures: ``shvisCoeffTex`` (texture path), ``shvisResponseTex`` (the camera response
LUT, :class:`ResponseTexture`, shared with the skybox), and with mirrors ``shvisEnvTex``
(the lat-long environment) and ``shvisNeighbourTex`` (the neighbours' premultiplied RGBA
lat-long map, bottom-up rows). All are float, linear, unmapped (:mod:`shvis.render.textures`).
:func:`tonemap_uniforms` sets the numbers of ``shaders/tonemap.glsl`` for the SH actors and
the skybox alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.lighting.environment import Environment
from shvis.lighting.tonemap import RESPONSE_LUT_SIZE, SRGB, CameraResponse
from shvis.render._vtk import (
    numpy_to_vtk,
    vtkActor,
    vtkDataObject,
    vtkOpenGLPolyDataMapper,
    vtkTexture,
)
from shvis.render.gpu_budget import EXTRA_SLOTS, MIRROR_SLOTS, TEXTURE_WIDTH, n_chunks_for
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
from shvis.render.variant import ShadingVariant
from shvis.shading.display import DisplayState


@dataclass(frozen=True)
class SlotLayout:
    """Where each float of a vertex sits in its slot row (offsets in slots).

    ``[0, n)`` the transfer T (n = (lmax+1)^2), ``n`` AO, ``n+1 .. n+3`` the bent normal
    (object frame); from :attr:`first_light` the lights' direct irradiance, R, G and B
    (``n_lights`` slots: 3 with any extracted light, else 0);
    from :attr:`second_set`, with ``keyframed``, the upper keyframe's T, AO and bent
    normal; from :attr:`mirror`, with ``mirrors``, the normal (3), f0, the specular weight
    and the transmission. The row is padded with zeros to whole vec4 chunks.
    """

    lmax: int
    n_lights: int = 0
    keyframed: bool = False
    mirrors: bool = False

    @property
    def n(self) -> int:
        """Transfer coefficients per set."""
        return (self.lmax + 1) ** 2

    @property
    def first_light(self) -> int:
        """Slot of the first light's cosine visibility."""
        return self.n + EXTRA_SLOTS

    @property
    def second_set(self) -> int:
        """First slot of the upper keyframe's set (where it would be without keyframes)."""
        return self.first_light + self.n_lights

    @property
    def n_blend(self) -> int:
        """Slots of the upper keyframe's set (0 without keyframes)."""
        return self.n + EXTRA_SLOTS if self.keyframed else 0

    @property
    def mirror(self) -> int:
        """First slot of a mirror part's normal, f0, specular weight and transmission."""
        return self.second_set + self.n_blend

    @property
    def extra_slots(self) -> int:
        """Slots beyond T, AO, bent and the lights: a second keyframe, mirror materials."""
        return self.n_blend + (MIRROR_SLOTS if self.mirrors else 0)

    @property
    def chunks(self) -> int:
        """vec4 chunks per vertex."""
        return n_chunks_for(self.lmax, self.n_lights + self.extra_slots)

    @property
    def n_slots(self) -> int:
        """Slots per vertex, padding included."""
        return 4 * self.chunks

    def zeros(self, n_points: int) -> np.ndarray:
        """An empty (n_points, n_slots) float32 slot array."""
        return np.zeros((n_points, self.n_slots), dtype=np.float32)

    def write_set(
        self,
        slots: np.ndarray,
        first: int,
        transfer: np.ndarray,
        ao: np.ndarray,
        bent: np.ndarray,
    ) -> None:
        """Write one set of T (N, >= n), AO (N,) and bent normal (N, 3) from slot ``first``."""
        n = self.n
        slots[:, first : first + n] = np.asarray(transfer, np.float32).reshape(len(slots), -1)[
            :, :n
        ]
        slots[:, first + n] = np.asarray(ao, dtype=np.float32)
        slots[:, first + n + 1 : first + n + 4] = np.asarray(bent, np.float32)

    def write_mirror(self, slots: np.ndarray, normals: np.ndarray, materials: np.ndarray) -> None:
        """Write the normals (N, 3) and (f0, specular, transmission) (N, 3) of mirror parts."""
        first = self.mirror
        slots[:, first : first + 3] = np.asarray(normals, dtype=np.float32)
        slots[:, first + 3 : first + 6] = materials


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


class SHProgram:
    """The actor, vertex data and shaders of one SH program.

    ``slots`` (N, ``layout.n_slots``) is the filled slot array, kept (not copied) for
    later uploads; ``path`` ``"attributes"`` or ``"texture"`` (checked by
    :func:`~shvis.render.gpu_budget.check_gpu_fit`), ``width`` the coefficient texture's
    row length; ``n_lamps`` near lamps; ``mirror_env`` the environment mirror parts
    reflect (needed when ``layout.mirrors``), ``neighbour_rows`` the neighbours' map as
    texture rows. The shading variant is compiled in by the first :meth:`show_variant`.
    """

    def __init__(
        self,
        bake: BakedMesh,
        slots: np.ndarray,
        layout: SlotLayout,
        path: str,
        width: int,
        n_lamps: int,
        response: ResponseTexture,
        mirror_env: Environment | None = None,
        neighbour_rows: np.ndarray | None = None,
    ) -> None:
        self.layout, self.path, self.n_lamps, self.slots = layout, path, n_lamps, slots
        self._width = width
        self._shown_visibility: np.ndarray | None = None
        mesh = bake.to_polydata()
        poly = pv.PolyData(mesh.points, mesh.faces)
        poly.point_data["Normals"] = np.asarray(bake.normals, np.float32)
        mapper = vtkOpenGLPolyDataMapper()
        mapper.SetInputData(poly)
        mapper.ScalarVisibilityOff()
        self.actor = actor = vtkActor()
        actor.SetMapper(mapper)
        self._poly = poly
        inputs, gather = self._map_slots(mapper)
        actor.GetProperty().SetTexture("shvisResponseTex", response.texture)
        if layout.mirrors:
            self._env_texture = latlong_texture(mirror_env)
            actor.GetProperty().SetTexture("shvisEnvTex", self._env_texture)
            self._neighbour_texture = float_texture(neighbour_rows, interpolate=True, repeat=True)
            actor.GetProperty().SetTexture("shvisNeighbourTex", self._neighbour_texture)
        self._vertex_dec = {
            "inputs": inputs,
            "tonemap": tonemap_library(),
            "lmax": str(layout.lmax),
            "reflect_dec": render_shader("sh_reflect_dec.glsl") if layout.mirrors else "",
        }
        self._variant: ShadingVariant | None = None
        self._add_shaders(gather)

    def _map_slots(self, mapper: vtkOpenGLPolyDataMapper) -> tuple[str, str]:
        """Map the slots to the shader (attributes or texture); the GLSL inputs and gather."""
        poly, slots, chunks = self._poly, self.slots, self.layout.chunks
        if self.path == "attributes":
            for k in range(chunks):
                poly.point_data[f"shvis_c{k}"] = np.ascontiguousarray(slots[:, 4 * k : 4 * k + 4])
                mapper.MapDataArrayToVertexAttribute(
                    f"shvisC{k}", f"shvis_c{k}", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
                )
            return attribute_inputs(chunks), attribute_gather(4 * chunks)
        poly.point_data["shvis_vertex_id"] = np.arange(poly.n_points, dtype=np.float32)
        mapper.MapDataArrayToVertexAttribute(
            "shvisVertexId", "shvis_vertex_id", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
        )
        self._texture = coefficient_texture(slots, self._width)
        self.actor.GetProperty().SetTexture("shvisCoeffTex", self._texture)
        return texture_inputs(), texture_gather(chunks, self._width)

    def _add_shaders(self, gather: str) -> None:
        """The shader replacements that do not depend on the variant."""
        layout, sp = self.layout, self.actor.GetShaderProperty()
        n = layout.n
        lights = (
            render_shader(
                "sh_lights_impl.glsl",
                n_lights=str(layout.n_lights),
                first_slot=str(layout.first_light),
            )
            if layout.n_lights
            else ""
        )
        blend = (
            render_shader(
                "sh_blend_impl.glsl", n_blend=str(layout.n_blend), second=str(layout.second_set)
            )
            if layout.n_blend
            else ""
        )
        local = (
            render_shader("sh_local_impl.glsl", n_coeffs=str(n), n_lamps=str(self.n_lamps))
            if self.n_lamps
            else ""
        )
        reflect = (
            render_shader("sh_reflect_impl.glsl", slot=str(layout.mirror)) if layout.mirrors else ""
        )
        sp.AddVertexShaderReplacement(
            "//VTK::Color::Impl",
            True,
            render_shader(
                "sh_vertex_impl.glsl",
                n_slots=str(layout.n_slots),
                n_coeffs=str(n),
                gather=gather,
                dot=dot_product(n),
                lights=lights,
                blend=blend,
                local=local,
                reflect=reflect,
            ),
            False,
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Color::Dec", True, render_shader("sh_fragment_dec.glsl"), False
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Light::Impl", True, render_shader("sh_fragment_impl.glsl"), False
        )

    @property
    def uniforms(self):
        """VTK's custom vertex uniforms of the actor."""
        return self.actor.GetShaderProperty().GetVertexCustomUniforms()

    @property
    def variant(self) -> ShadingVariant | None:
        """The branches compiled in (None until the first :meth:`show_variant`)."""
        return self._variant

    def show_variant(self, variant: ShadingVariant) -> None:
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

    def upload(self, first: int, count: int) -> None:
        """Send slots ``first .. first + count - 1`` of every vertex to the GPU."""
        if self.path == "attributes":
            for chunk in range(first // 4, (first + count - 1) // 4 + 1):
                self._poly.point_data[f"shvis_c{chunk}"] = np.ascontiguousarray(
                    self.slots[:, 4 * chunk : 4 * chunk + 4]
                )
            self._poly.Modified()
        else:
            fresh = coefficient_texture(self.slots, self._width)
            self._texture.SetInputData(fresh.GetInput())
            self._texture.Modified()

    def upload_visibility(self, visibility: np.ndarray) -> None:
        """Write the lights' direct slots (N, n_lights) into the vertex data (when changed)."""
        if self._shown_visibility is not None and np.array_equal(
            visibility, self._shown_visibility
        ):
            return
        first, k = self.layout.first_light, visibility.shape[1]
        self.slots[:, first : first + k] = visibility
        self.upload(first, k)
        self._shown_visibility = visibility.copy()

    def set_points(self, points: np.ndarray) -> None:
        """Move the vertices (N, 3), object frame (a keyframed part's pose)."""
        self._poly.points = points

    def show_neighbour_view(self, rows: np.ndarray) -> None:
        """New data for the neighbours' map: (H, W, 4) float32 texture rows, bottom-up."""
        image = self._neighbour_texture.GetInput()
        rows = np.ascontiguousarray(rows)
        h, w, c = rows.shape
        image.SetDimensions(w, h, 1)
        image.GetPointData().SetScalars(numpy_to_vtk(rows.reshape(-1, c), deep=True))
        image.Modified()
