"""SH-lit actors: baked transfer as vertex attributes, the dot product in GLSL.

:func:`add_sh_mesh` builds a ``vtkOpenGLPolyDataMapper`` (PyVista's ``add_mesh`` mapper
cannot map vertex attributes), maps the transfer vector plus AO as vec4 point-data
arrays ``shvis_c<k>`` (one array per vec4 chunk: a single 16-component array read as a
``mat4`` renders garbage silently), adds the shader replacements of ``shaders/`` and
returns an :class:`SHMeshController`. Every per-frame quantity is a uniform: changing the
light, rotation, mode, exposure, gamma, operator, scale, AO strength or albedo re-renders
(``plotter.render()``, a no-op before the first render) without recompiling the program.

Frames: the transfer lives in the mesh's object frame. With the object turned by
``R_obj`` (the actor's orientation) the light it needs is ``L' = rotate(L, R_obj^T)``
where ``L`` are world-frame light coefficients (``Environment.project`` already includes
the environment's orientation).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pyvista as pv
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkRenderingCore import vtkActor, vtkTexture
from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLPolyDataMapper

from shvis.bake.shade import default_ao_exponent
from shvis.lighting.tonemap import OPERATOR_IDS
from shvis.render.shaders import (
    attribute_gather,
    attribute_inputs,
    render_shader,
    texture_gather,
    texture_inputs,
    tonemap_library,
)
from shvis.render.textures import float_texture
from shvis.sh import rotate, rotation_blocks
from shvis.sh.conventions import check_coeffs, check_rotation, lmax_of

#: vec4 attributes beside position and normal (GL_MAX_VERTEX_ATTRIBS is 16 on llvmpipe).
MAX_ATTRIBUTE_CHUNKS = 14

#: Row length of the coefficient texture (GL_MAX_TEXTURE_SIZE is 16384 here).
TEXTURE_WIDTH = 8192

PATHS = ("auto", "attributes", "texture")

DISPLAY_MODES = ("sh_ao", "sh", "ao", "band:<l>", "coeff:<i>", "cpu_reference")


class SHWarning(UserWarning):
    """A requested band limit was clamped to what the bake or the light provides."""


@dataclass(frozen=True)
class ParsedMode:
    """A display mode split into its kind and argument."""

    kind: str
    arg: int | None = None


def parse_mode(mode: str, lmax: int) -> ParsedMode:
    """``"sh_ao"``, ``"sh"``, ``"ao"``, ``"band:<l>"``, ``"coeff:<i>"``, ``"cpu_reference"``."""
    if mode in ("sh_ao", "sh", "ao", "cpu_reference"):
        return ParsedMode(mode)
    kind, _, arg = mode.partition(":")
    if kind in ("band", "coeff") and arg.isdigit():
        value = int(arg)
        limit = lmax if kind == "band" else (lmax + 1) ** 2 - 1
        if value > limit:
            raise ValueError(f"display mode {mode!r}: {kind} must be <= {limit} at lmax {lmax}")
        return ParsedMode(kind, value)
    raise ValueError(f"unknown display mode {mode!r}; choose one of {', '.join(DISPLAY_MODES)}")


def coefficient_mask(mode: ParsedMode, lmax: int) -> np.ndarray:
    """Per-coefficient 1/0 mask selecting what a mode shows."""
    n = (lmax + 1) ** 2
    mask = np.ones(n)
    if mode.kind == "band":
        mask[:] = 0.0
        mask[mode.arg**2 : (mode.arg + 1) ** 2] = 1.0
    elif mode.kind == "coeff":
        mask[:] = 0.0
        mask[mode.arg] = 1.0
    return mask


def coefficient_texture(slots: np.ndarray) -> vtkTexture:
    """A float RGBA texture of per-vertex vec4 chunks, row-wrapped at ``TEXTURE_WIDTH``.

    Texel ``v * k_chunks + k`` holds chunk ``k`` of vertex ``v``; no interpolation, no
    mipmaps, scalars passed as they are (``SetColorModeToDirectScalars``).
    """
    texels = slots.reshape(-1, 4)
    height = -(-len(texels) // TEXTURE_WIDTH)
    if height > 16384:
        raise ValueError(f"{len(texels)} texels exceed a 16384 x {TEXTURE_WIDTH} texture")
    data = np.zeros((height * TEXTURE_WIDTH, 4), dtype=np.float32)
    data[: len(texels)] = texels
    return float_texture(data.reshape(height, TEXTURE_WIDTH, 4))


class SHMeshController:
    """The handle of one SH-lit mesh in a plotter: set light, rotation and display state."""

    def __init__(
        self,
        plotter: pv.Plotter,
        baked: pv.PolyData,
        light: np.ndarray,
        lmax: int | None = None,
        mode: str = "sh_ao",
        exposure: float = 0.0,
        operator: str = "reinhard",
        gamma: float | None = None,
        sh_scale: float = 1.0,
        ao_exponent: float | None = None,
        albedo=(1.0, 1.0, 1.0),
        path: str = "auto",
    ) -> None:
        if "sh_transfer" not in baked.point_data:
            raise ValueError(
                "mesh has no 'sh_transfer': bake it first (`shvis bake MESH` or "
                "shvis.bake.bake) -- render needs per-vertex transfer"
            )
        self.plotter = plotter
        self.baked = baked
        light = check_coeffs(light)
        baked_lmax = lmax_of(baked.point_data["sh_transfer"].shape[1])
        light_lmax = lmax_of(light.shape[0])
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
        self.lmax = lmax
        self.n = (lmax + 1) ** 2
        n_slots = self.n + 1  # + AO
        self.n_chunks = -(-n_slots // 4)
        if path not in PATHS:
            raise ValueError(f"path must be one of {', '.join(PATHS)}, got {path!r}")
        if path == "auto":
            path = "attributes" if self.n_chunks <= MAX_ATTRIBUTE_CHUNKS else "texture"
        if path == "attributes" and self.n_chunks > MAX_ATTRIBUTE_CHUNKS:
            raise ValueError(
                f"lmax {lmax} needs {self.n_chunks} vec4 attributes; at most "
                f"{MAX_ATTRIBUTE_CHUNKS} fit (lmax <= 6): use path='texture'"
            )
        self.path = path
        self._light_world = light[: self.n].astype(np.float64)
        self._rotation = np.eye(3)
        self._dirty_light = True
        self.actor, self.mapper = self._build()
        self._cpu_actor = None
        # every uniform must exist before the first render builds the program: VTK
        # declares custom uniforms only when it compiles (QtInteractor renders on add)
        self.set_display(
            mode=mode,
            exposure=exposure,
            operator=operator,
            gamma=gamma,
            sh_scale=sh_scale,
            ao_exponent=default_ao_exponent(baked) if ao_exponent is None else ao_exponent,
            albedo=albedo,
        )
        plotter.add_actor(self.actor, reset_camera=False, name=None)

    # ------------------------------------------------------------------ construction
    def _build(self):
        t = np.asarray(self.baked.point_data["sh_transfer"], dtype=np.float32)[:, : self.n]
        ao = np.asarray(self.baked.point_data["ao"], dtype=np.float32)[:, None]
        slots = np.zeros((self.baked.n_points, self.n_chunks * 4), dtype=np.float32)
        slots[:, : self.n] = t
        slots[:, self.n] = ao[:, 0]
        poly = pv.PolyData(self.baked.points, self.baked.faces)
        poly.point_data["Normals"] = np.asarray(self.baked.point_data["Normals"], np.float32)
        mapper = vtkOpenGLPolyDataMapper()
        mapper.SetInputData(poly)
        mapper.ScalarVisibilityOff()
        actor = vtkActor()
        actor.SetMapper(mapper)
        if self.path == "attributes":
            for k in range(self.n_chunks):
                poly.point_data[f"shvis_c{k}"] = np.ascontiguousarray(slots[:, 4 * k : 4 * k + 4])
                mapper.MapDataArrayToVertexAttribute(
                    f"shvisC{k}", f"shvis_c{k}", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
                )
            inputs, gather = attribute_inputs(self.n_chunks), attribute_gather(4 * self.n_chunks)
        else:
            poly.point_data["shvis_vertex_id"] = np.arange(poly.n_points, dtype=np.float32)
            mapper.MapDataArrayToVertexAttribute(
                "shvisVertexId", "shvis_vertex_id", vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
            )
            self._texture = coefficient_texture(slots)
            actor.GetProperty().SetTexture("shvisCoeffTex", self._texture)
            inputs, gather = texture_inputs(), texture_gather(self.n_chunks, TEXTURE_WIDTH)
        sp = actor.GetShaderProperty()
        sp.AddVertexShaderReplacement(
            "//VTK::Color::Dec",
            True,
            render_shader("sh_vertex_dec.glsl", inputs=inputs, tonemap=tonemap_library()),
            False,
        )
        sp.AddVertexShaderReplacement(
            "//VTK::Color::Impl",
            True,
            render_shader(
                "sh_vertex_impl.glsl",
                n_slots=str(4 * self.n_chunks),
                n_coeffs=str(self.n),
                gather=gather,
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
        return actor, mapper

    # ------------------------------------------------------------------ state
    @property
    def rotation(self) -> np.ndarray:
        """The object's rotation (object -> world), as the light was last rotated for."""
        return self._rotation.copy()

    @property
    def vertex_uniforms(self):
        """VTK's custom vertex uniforms of this actor (for inspection and tests)."""
        return self.actor.GetShaderProperty().GetVertexCustomUniforms()

    def set_light(self, light: np.ndarray, render: bool = True) -> None:
        """New world-frame light coefficients (truncated to this actor's lmax)."""
        light = check_coeffs(light)
        if light.shape[0] < self.n:
            raise ValueError(f"light has {light.shape[0]} coefficients, this mesh shows {self.n}")
        self._light_world = light[: self.n].astype(np.float64)
        self._dirty_light = True
        self.upload_light()
        if render:
            self.plotter.render()

    def set_rotation(self, R: np.ndarray, render: bool = True) -> None:
        """Turn the object by ``R`` (about its origin); the light follows as ``R^T``."""
        self._rotation = check_rotation(R)
        m = np.eye(4)
        m[:3, :3] = self._rotation
        self.actor.SetUserMatrix(pv.vtkmatrix_from_array(m))
        if self._cpu_actor is not None:
            self._cpu_actor.SetUserMatrix(self.actor.GetUserMatrix())
        self._dirty_light = True
        self.upload_light()
        if render:
            self.plotter.render()

    def follow_actor(self, render: bool = True) -> None:
        """Light the object for the rotation in the actor's own matrix.

        Used after the user turned it with VTK's actor interaction; ``R`` is the nearest
        rotation to the matrix's upper-left 3x3.
        """
        m = pv.array_from_vtkmatrix(self.actor.GetMatrix())[:3, :3]
        u, _, vt = np.linalg.svd(m)  # drop scale; nearest rotation
        self._rotation = u @ vt
        self._dirty_light = True
        self.upload_light()
        if render:
            self.plotter.render()

    def upload_light(self) -> None:
        """Rotate the light into the object frame and upload it, if anything changed.

        This is the per-frame CPU work: the rotation blocks for ``R_obj^T`` and one
        ``SetUniform1fv`` of ``3 n`` floats.
        """
        if not self._dirty_light:
            return
        blocks = rotation_blocks(self._rotation.T, self.lmax)
        local = rotate(self._light_world, None, blocks=blocks)
        self.vertex_uniforms.SetUniform1fv(
            "shvisLight", 3 * self.n, local.astype(np.float32).ravel().tolist()
        )
        self._dirty_light = False

    def set_display(
        self,
        mode: str | None = None,
        exposure: float | None = None,
        operator: str | None = None,
        gamma: float | None = None,
        sh_scale: float | None = None,
        ao_exponent: float | None = None,
        albedo=None,
        *,
        reset_gamma: bool = False,
        render: bool = True,
    ) -> None:
        """Change display uniforms; ``None`` keeps a value (``reset_gamma`` -> sRGB)."""
        u = self.vertex_uniforms
        if mode is not None:
            parsed = parse_mode(mode, self.lmax)
            self.mode = mode
            u.SetUniform1fv("shvisMask", self.n, coefficient_mask(parsed, self.lmax).tolist())
            u.SetUniformf("shvisAoOnly", 1.0 if parsed.kind == "ao" else 0.0)
            self._show_cpu(parsed.kind == "cpu_reference")
        if exposure is not None:
            self.exposure = float(exposure)
            u.SetUniformf("shvisExposure", self.exposure)
        if operator is not None:
            if operator not in OPERATOR_IDS:
                raise ValueError(
                    f"unknown tonemap operator {operator!r}; choose one of "
                    f"{', '.join(OPERATOR_IDS)}"
                )
            self.operator = operator
            u.SetUniformi("shvisOperator", OPERATOR_IDS[operator])
        if gamma is not None or reset_gamma or not hasattr(self, "gamma"):
            self.gamma = None if reset_gamma else gamma
            u.SetUniformf("shvisGamma", float(self.gamma) if self.gamma else -1.0)
        if sh_scale is not None:
            u.SetUniformf("shvisScale", float(sh_scale))
        if ao_exponent is not None:
            self.ao_exponent = float(ao_exponent)
            u.SetUniformf("shvisAoExponent", self.ao_exponent)
        if albedo is not None:
            self.albedo = np.broadcast_to(np.asarray(albedo, float), (3,)).copy()
            u.SetUniform3f("shvisAlbedo", self.albedo.tolist())
        self.upload_light()
        if self._cpu_actor is not None and self._cpu_actor.GetVisibility():
            self._refresh_cpu()
        if render:
            self.plotter.render()

    # ------------------------------------------------------------------ CPU reference
    def cpu_colors(self) -> np.ndarray:
        """Per-vertex display colours (N, 3) uint8, computed on the CPU.

        :func:`shvis.bake.shade` and the Python tonemap: the oracle of the shader path.
        """
        from shvis.bake.shade import shade
        from shvis.lighting.tonemap import to_uint8, tonemap

        blocks = rotation_blocks(self._rotation.T, self.lmax)
        local = rotate(self._light_world, None, blocks=blocks)
        rgb = shade(
            self.baked, local, albedo=self.albedo, ao_exponent=self.ao_exponent, lmax=self.lmax
        )
        return to_uint8(tonemap(rgb, self.exposure, self.operator, self.gamma))

    def _show_cpu(self, on: bool) -> None:
        if on and self._cpu_actor is None:
            mesh = pv.PolyData(self.baked.points, self.baked.faces)
            mesh.point_data["shvis_rgb"] = (
                self.cpu_colors()
                if hasattr(self, "albedo")
                else (np.zeros((self.baked.n_points, 3), np.uint8))
            )
            self._cpu_mesh = mesh
            self._cpu_actor = self.plotter.add_mesh(
                mesh,
                scalars="shvis_rgb",
                rgb=True,
                lighting=False,
                show_scalar_bar=False,
                reset_camera=False,
            )
            self._cpu_actor.SetUserMatrix(self.actor.GetUserMatrix())
        if self._cpu_actor is not None:
            self._cpu_actor.SetVisibility(on)
        self.actor.SetVisibility(not on)

    def _refresh_cpu(self) -> None:
        self._cpu_mesh.point_data["shvis_rgb"] = self.cpu_colors()
        self._cpu_actor.SetUserMatrix(self.actor.GetUserMatrix())


def add_sh_mesh(
    plotter: pv.Plotter, baked: pv.PolyData, light: np.ndarray, lmax: int | None = None, **display
) -> SHMeshController:
    """Add a baked mesh lit by world-frame SH ``light`` (n^2, 3); returns its controller.

    Keyword arguments: ``mode`` (see :data:`DISPLAY_MODES`), ``exposure`` (stops),
    ``operator``, ``gamma`` (None: sRGB), ``sh_scale``, ``ao_exponent`` (default: 1 for
    unshadowed bakes, 0 otherwise), ``albedo``.
    """
    return SHMeshController(plotter, baked, light, lmax=lmax, **display)
