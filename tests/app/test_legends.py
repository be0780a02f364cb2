"""Legends and panel axes carry their units, with titles clear of the tick labels."""

import pytest

from shvis.app.panels.base import PlotPanel
from shvis.render.legend import AO_TITLE, TITLE_GAP_PX

#: What each panel's axis labels must name (a unit, or the range of a unitless value).
UNITS = {
    "Accuracy": ["(%)"],
    "AO field": ["0-1"],
    "Band spectrum": ["map units"],
    "Speed vs accuracy": ["(s)", "(%)"],
    "Sample distribution": ["(rad)"],
}


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_panel_titles_clear_their_tick_labels_and_axes_name_units(window, qtbot):
    window.resize(1280, 720)
    try:
        window.flush_panels()
        charted = []
        for title, panel in window.panels.items():
            if not isinstance(panel, PlotPanel):
                continue
            panel.parentWidget().raise_()  # a tab in front: the size it is seen at
            qtbot.waitUntil(panel.isVisible, timeout=5000)
            qtbot.wait(50)
            panel.refresh()
            panel.canvas.draw()
            renderer = panel.canvas.get_renderer()
            labels = []
            for ax in panel.figure.axes:
                ticks = [*ax.get_xticklabels(), *ax.get_yticklabels()]
                boxes = [t.get_window_extent(renderer) for t in ticks if t.get_text()]
                if ax.get_title():
                    head = ax.title.get_window_extent(renderer)
                    for box in boxes:
                        assert not _overlaps(head, box), (title, ax.get_title())
                labels += [ax.get_xlabel(), ax.get_ylabel()]
            if not any(labels):  # a notice in place of a plot (no reference traced yet)
                continue
            charted.append(title)
            for unit in UNITS.get(title, []):
                assert any(unit in label for label in labels), (title, labels)
        assert {"AO field", "Band spectrum", "Speed vs accuracy"} <= set(charted)
    finally:
        window.resize(1200, 800)


@pytest.mark.parametrize("mode", ["band:1", "coeff:2", "ao"])
def test_scalar_bars_name_their_units_and_keep_the_title_off_the_labels(window, mode):
    window.model.set_display(mode=mode)
    bar = window.view.legend.actor
    assert bar is not None and bar.GetVisibility()
    title = bar.GetTitle()
    assert title == AO_TITLE if mode == "ao" else ("map units" in title and mode in title)
    # pixel sizes, not scaled to the bar, and a gap between the title and the bar's top
    assert bar.GetUnconstrainedFontSize()
    assert bar.GetVerticalTitleSeparation() == TITLE_GAP_PX
    title_px = bar.GetTitleTextProperty().GetFontSize()
    label_px = bar.GetLabelTextProperty().GetFontSize()
    assert TITLE_GAP_PX >= label_px / 2 + 2  # the top label reaches half its height up
    assert title_px <= 2 * label_px
    window.model.set_display(mode="sh_ao")
    assert window.view.legend.actor is None
