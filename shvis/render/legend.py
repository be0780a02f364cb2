"""Colour legends (VTK scalar bars) for the views that show a quantity, not a picture.

``ao``: AO in [0, 1] as the grey it is drawn with. ``band:<l>`` / ``coeff:<i>``: signed
radiance on the diverging map (:func:`shvis.lighting.tonemap.diverging`), whose ends
stand for ``+-top``, the mesh's own scale (:func:`shvis.shading.shade.signed_scale_top`,
whatever the exposure). ``error``: the relative error in per cent on the
error map, up to the scale's top, and a swatch of the colour of the vertices below the
reference's noise (the table's NaN colour, labelled
:data:`~shvis.accuracy.error.BELOW_NOISE_LABEL`). Every other mode is a tonemapped picture and
gets no legend. The bar's colours are made by the same function as the mesh's, so the
two cannot disagree.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.accuracy.error import BELOW_NOISE_COLOR, BELOW_NOISE_LABEL, error_colors
from shvis.lighting.tonemap import diverging
from shvis.render._vtk import vtkLookupTable, vtkScalarBarActor
from shvis.shading.display import DisplayState
from shvis.shading.shade import signed_stops

ENTRIES = 256
#: Where the bar sits (viewport fractions: lower left corner, width and height).
BAR_POSITION = (0.87, 0.06)
BAR_SIZE = (0.1, 0.7)
#: Title and tick-label heights (pixels) and the gap (pixels) between the title and the bar.
TITLE_FONT_PX = 16
LABEL_FONT_PX = 14
TITLE_GAP_PX = 16
#: The titles' units: AO is a fraction of the hemisphere; radiance is in the map's own
#: units (W sr^-1 m^-2 where the map is physical: shvis never rescales it).
AO_TITLE = "AO (0-1)"
RADIANCE_TITLE = "radiance\n(map units)"


def legend_table(
    state: DisplayState, error_top: float = 0.0, signed_top: float = 1.0
) -> tuple[vtkLookupTable, str] | None:
    """The lookup table and title a state's legend shows, or None for pictures.

    ``error_top``: the top of the ``error`` mode's scale (a fraction), ``signed_top`` the
    top of a band or coefficient view's (radiance), as the mesh shows them.
    """
    parsed = state.parsed
    if parsed.kind == "error":
        values = np.linspace(0.0, error_top, ENTRIES)
        colours = error_colors(values, error_top)
        low, high, title = 0.0, 100.0 * error_top, "error %"
    elif parsed.kind == "ao":
        values = np.linspace(0.0, 1.0, ENTRIES)
        colours, low, high, title = np.repeat(values[:, None], 3, axis=1), 0.0, 1.0, AO_TITLE
    elif parsed.signed:
        high, low = signed_top, -signed_top
        values = np.linspace(low, high, ENTRIES)
        colours = diverging(np.repeat(values[:, None], 3, axis=1), signed_stops(signed_top))
        title = f"{state.mode}\n{RADIANCE_TITLE}"
    else:
        return None
    table = vtkLookupTable()
    table.SetNumberOfTableValues(ENTRIES)
    table.SetRange(low, high)
    for i, (r, g, b) in enumerate(colours):
        table.SetTableValue(i, float(r), float(g), float(b), 1.0)
    if parsed.kind == "error":
        table.SetNanColor(*BELOW_NOISE_COLOR, 1.0)
    table.Build()
    return table, title


class Legend:
    """At most one scalar bar in a plotter, following :meth:`show`."""

    def __init__(self, plotter: pv.Plotter) -> None:
        self.plotter = plotter
        self.actor: vtkScalarBarActor | None = None
        self.title: str | None = None
        self.nan_label: str | None = None

    def show(self, state: DisplayState, error_top: float = 0.0, signed_top: float = 1.0) -> None:
        """The legend ``state`` calls for (or none); the tops: see :func:`legend_table`."""
        made = legend_table(state, error_top, signed_top)
        if made is None:
            self.hide()
            return
        table, title = made
        if self.actor is None:
            self.actor = vtkScalarBarActor()
            self.actor.SetNumberOfLabels(5)
            self.actor.SetPosition(*BAR_POSITION)
            self.actor.SetWidth(BAR_SIZE[0])
            self.actor.SetHeight(BAR_SIZE[1])
            self.actor.SetLabelFormat("%-#6.3g")
            # fixed pixel sizes and a gap: the title clears the top label (a half label
            # above the bar's end) at any window size
            self.actor.UnconstrainedFontSizeOn()
            self.actor.GetTitleTextProperty().SetFontSize(TITLE_FONT_PX)
            self.actor.GetTitleTextProperty().BoldOff()
            self.actor.GetLabelTextProperty().SetFontSize(LABEL_FONT_PX)
            self.actor.SetVerticalTitleSeparation(TITLE_GAP_PX)
            self.plotter.renderer.AddViewProp(self.actor)
        self.actor.SetLookupTable(table)
        self.actor.SetTitle(title)
        below = state.parsed.kind == "error"
        self.actor.SetDrawNanAnnotation(below)
        self.actor.SetNanAnnotation(BELOW_NOISE_LABEL if below else "")
        self.title = title
        #: The label of the "below the reference's noise" swatch, or None without one.
        self.nan_label = BELOW_NOISE_LABEL if below else None

    def hide(self) -> None:
        """Take the scalar bar away."""
        if self.actor is not None:
            self.plotter.renderer.RemoveViewProp(self.actor)
            self.actor = None
            self.title = None
            self.nan_label = None
