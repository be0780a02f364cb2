"""The CPU reference actor: a mesh's CPU-computed picture drawn by plain VTK.

The ``cpu_reference``, ``error`` and ``ringing`` views
(:data:`~shvis.shading.display.CPU_KINDS`) show per-vertex colours computed in numpy
instead of the shader's: an unlit copy of the mesh
(same points and faces, object frame) with point data ``shvis_rgb`` (N, 3) uint8 -- or
(N, 4) with glass parts, the fourth column the opacity the shader gives them -- drawn
as direct RGB(A) scalars. :class:`CpuActor` follows the GPU actor's placement and
stands in for it; :func:`reference_picture` and :func:`error_picture` make its colours.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.accuracy.error import error_colors
from shvis.render._vtk import vtkActor
from shvis.shading.display import DisplayState
from shvis.shading.shade import ObjectLight, display_colors, display_opacity, ringing_colors


def reference_picture(
    baked: pv.PolyData, lit: ObjectLight, state: DisplayState, glass: bool, ringing: bool = False
) -> np.ndarray:
    """The CPU reference's colours (N, 3) uint8 of ``state``; with ``glass`` (N, 4).

    ``ringing``: negative-irradiance vertices marked (the ``ringing`` view).
    """
    colors = (ringing_colors if ringing else display_colors)(baked, lit, state)
    if not glass:
        return colors
    alpha = display_opacity(lit, baked, state)
    return np.column_stack([colors, np.round(255 * alpha).astype(np.uint8)])


def error_picture(errors: np.ndarray, top: float, below: np.ndarray | None = None) -> np.ndarray:
    """Relative errors (N,) on the error map up to ``top`` (a fraction), (N, 3) uint8.

    ``below`` (N,) bool: vertices below the reference's noise, in their own colour.
    """
    return np.round(255 * error_colors(errors, top, below)).astype(np.uint8)


class CpuActor:
    """An unlit copy of a mesh showing given vertex colours, added to ``plotter``."""

    def __init__(self, plotter: pv.Plotter, mesh: pv.PolyData, colors: np.ndarray) -> None:
        self._mesh = pv.PolyData(mesh.points, mesh.faces)
        self._mesh.point_data["shvis_rgb"] = colors
        self.actor = plotter.add_mesh(
            self._mesh,
            scalars="shvis_rgb",
            rgb=True,
            lighting=False,
            show_scalar_bar=False,
            reset_camera=False,
        )

    def show(self, colors: np.ndarray) -> None:
        """New vertex colours (N, 3 or 4) uint8."""
        self._mesh.point_data["shvis_rgb"] = colors

    def set_points(self, points: np.ndarray) -> None:
        """Move the vertices (N, 3), object frame (a keyframed part's pose)."""
        self._mesh.points = points

    def follow(self, gpu: vtkActor, visible: bool) -> None:
        """Take ``gpu``'s placement (user matrix, position, orientation); show if ``visible``."""
        self.actor.SetUserMatrix(gpu.GetUserMatrix())
        self.actor.SetPosition(gpu.GetPosition())
        self.actor.SetOrientation(gpu.GetOrientation())
        self.actor.SetVisibility(visible)
