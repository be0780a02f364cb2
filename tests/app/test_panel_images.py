"""Each panel at a small fixed size against its cached picture.

Regenerate after an intended change with ``SHVIS_REGENERATE_IMAGES=1 pytest
tests/app/test_panel_images.py`` (the test then writes the cache and fails, so a
regeneration is never silent).
"""

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shvis.app.model import MeshEntry, SceneModel
from shvis.app.panels.ao import AOPanel
from shvis.app.panels.samples import SamplesPanel
from shvis.app.panels.sparsity import SparsityPanel
from shvis.app.panels.spectrum import SpectrumPanel
from shvis.lighting import synthetic as S
from shvis.shading.display import DisplayState
from tests.app.conftest import grab_array

CACHE = Path(__file__).parent / "image_cache"
SIZE = (420, 320)
#: Fraction of pixels allowed to differ by more than 32 levels (font hinting, antialiasing).
MAX_CHANGED_FRACTION = 0.01


@pytest.fixture(scope="module")
def model(small_baked):
    m = SceneModel(display=DisplayState(lmax=4))
    m.set_environment(S.sun_sky().to_environment(256))
    m.add_mesh(MeshEntry("blob", small_baked))
    m.set_env_angles(30.0, 10.0, 0.0)
    return m


@pytest.mark.parametrize(
    "cls", [SpectrumPanel, SparsityPanel, AOPanel, SamplesPanel], ids=lambda c: c.__name__
)
def test_panel_picture(qtbot, model, cls):
    panel = cls(model)
    qtbot.addWidget(panel)
    panel.resize(*SIZE)
    panel.show()
    qtbot.waitExposed(panel)
    panel.refresh()
    got = grab_array(panel)
    assert got.std() > 10  # not blank
    path = CACHE / f"panel_{cls.__name__}.png"
    if os.environ.get("SHVIS_REGENERATE_IMAGES"):
        Image.fromarray(got).save(path)
        pytest.fail(f"regenerated {path}")
    want = np.asarray(Image.open(path).convert("RGB"))
    assert got.shape == want.shape
    changed = (np.abs(got.astype(int) - want).max(axis=2) > 32).mean()
    assert changed < MAX_CHANGED_FRACTION
    panel.close()
