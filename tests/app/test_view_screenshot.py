"""File → Save view screenshot: the 3-D view alone, as the view shows it."""

import numpy as np
from PIL import Image

from tests.app.conftest import grab_array


def test_view_screenshot_is_the_view_at_its_size(window, tmp_path):
    window.model.set_selected(None)  # no yellow box
    path = window.save_view_screenshot(tmp_path / "shots" / "view.png")
    saved = np.asarray(Image.open(path).convert("RGB"), int)
    view = window.plotter.interactor
    assert saved.shape[:2] == (view.height(), view.width())
    shown = grab_array(view).astype(int)  # Qt's read-back of the widget, not VTK's
    assert shown.shape == saved.shape
    assert saved.std() > 10  # a picture: mesh and sky
    assert np.abs(saved - shown).mean() < 1.0 and np.percentile(np.abs(saved - shown), 99) <= 3
    assert [p.name for p in (tmp_path / "shots").iterdir()] == ["view.png"]  # no temporary left
