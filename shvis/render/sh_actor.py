"""Adding SH-lit meshes and their near lamps to a plotter: the render package's entry points.

:func:`add_sh_mesh` puts a baked mesh (``pyvista.PolyData`` with the point data of
:class:`~shvis.bake.baked.BakedMesh`) lit by world-frame SH light coefficients (n^2, 3)
into a plotter and returns its :class:`~shvis.render.mesh_controller.SHMeshController`;
the band limit shown is the smaller of the bake's and the light's unless asked for (a
request above it is clamped), each with an :class:`SHWarning`. :func:`add_lamp_actor`
draws a near lamp (world frame) in its tonemapped colour at an exposure in stops.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pyvista as pv

from shvis.accuracy.reference import ReferenceIrradiance
from shvis.bake.baked import BakedMesh
from shvis.bake.keyframes import KeyframeBake
from shvis.lighting.lights import DirectionalLight
from shvis.lighting.local import NearLight, RectLight
from shvis.lighting.tonemap import tonemap
from shvis.render.mesh_controller import SHMeshController
from shvis.sh.conventions import check_coeffs, lmax_of
from shvis.shading.display import DisplayState


class SHWarning(UserWarning):
    """A requested band limit was clamped to what the bake or the light provides."""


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
    baked_lmax = BakedMesh.from_polydata(baked).lmax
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
