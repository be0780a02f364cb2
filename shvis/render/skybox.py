"""The HDR environment behind the scene, with the objects' orientation and tonemap.

A full-screen quad at the far plane whose fragment shader (``shaders/skybox_fs.glsl``)
looks the float lat-long texture up in each pixel's direction with shvis' own mapping
and applies the same GLSL tonemap as the SH objects. (VTK's ``vtkSkybox`` keeps its shader
on an internal actor that cannot take replacements, and mirrors the lat-long mapping.)
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.lighting import Environment
from shvis.render._vtk import vtkActor, vtkOpenGLPolyDataMapper
from shvis.render.program import ResponseTexture, tonemap_uniforms
from shvis.render.shaders import render_shader, tonemap_library
from shvis.render.textures import latlong_texture
from shvis.render.variant import ToneVariant, tone_variant
from shvis.sh.conventions import check_rotation
from shvis.shading.display import DisplayState

#: Half-depth of the sky quad's bounds (see :class:`Skybox`).
CULL_PROOF = 1e9

#: ``vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE``: points reach the shader as given.
DISABLE_SHIFT_SCALE = 0


class Skybox:
    """A tonemapped HDR skybox in a plotter; :meth:`set_display` mirrors the SH actors'."""

    def __init__(
        self,
        plotter: pv.Plotter,
        env: Environment,
        state: DisplayState | None = None,
    ) -> None:
        self.plotter = plotter
        # the shader uses x, y only; z spans +-CULL_PROOF so that VTK's frustum culler,
        # which judges props by their bounds, never drops the sky (UseBoundsOff keeps it
        # out of reset_camera and the clipping range)
        quad = pv.PolyData(
            np.array(
                [
                    [-1, -1, -CULL_PROOF],
                    [1, -1, CULL_PROOF],
                    [1, 1, -CULL_PROOF],
                    [-1, 1, CULL_PROOF],
                ],
                float,
            ),
            np.array([4, 0, 1, 2, 3]),
        )
        mapper = vtkOpenGLPolyDataMapper()
        mapper.SetVBOShiftScaleMethod(DISABLE_SHIFT_SCALE)  # vertexMC.xy must stay +-1
        mapper.SetInputData(quad)
        self.actor = vtkActor()
        self.actor.SetMapper(mapper)
        self.actor.SetTexture(latlong_texture(env))
        self.response = ResponseTexture()
        self.actor.GetProperty().SetTexture("shvisResponseTex", self.response.texture)
        self.actor.PickableOff()
        self.actor.UseBoundsOff()  # never part of reset_camera's bounds
        sp = self.actor.GetShaderProperty()
        sp.AddVertexShaderReplacement(
            "//VTK::PositionVC::Dec", True, render_shader("skybox_vs_dec.glsl"), False
        )
        sp.AddVertexShaderReplacement(
            "//VTK::PositionVC::Impl", True, render_shader("skybox_vs_impl.glsl"), False
        )
        self._quad = quad
        self._tone: ToneVariant | None = None
        self.set_orientation(env.orientation)  # uniforms first: see SHMeshController
        self.set_display(state or DisplayState())
        plotter.add_actor(self.actor, reset_camera=False, render=False)

    def set_orientation(self, R: np.ndarray) -> None:
        """Orientation of the environment: image direction ``d`` shows at world ``R d``."""
        R = check_rotation(R)
        u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
        for name, column in zip(("shvisSkyX", "shvisSkyY", "shvisSkyZ"), R.T, strict=True):
            u.SetUniform3f(name, column.tolist())

    def set_display(self, state: DisplayState) -> None:
        """Exposure, operator, encoding and response curve of ``state``, as the meshes'."""
        tone = tone_variant(state)
        if tone != self._tone:  # the branches are constants of the program
            self.actor.GetShaderProperty().SetFragmentShaderCode(
                render_shader("skybox_fs.glsl", tonemap=tonemap_library(), tone_variant=tone.glsl())
            )
            self._tone = tone
        tonemap_uniforms(self.actor.GetShaderProperty().GetFragmentCustomUniforms(), state)
        self.response.show(state.response)
