"""Image regression against cached PNGs (pytest-pyvista; small sizes, no multisampling).

Regenerate after an intended change with ``pytest tests/render --reset_image_cache``.
"""

import numpy as np
import pytest

from shvis.lighting import synthetic as S
from shvis.render.lobes import add_lobe, basis_lobe
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.render.skybox import Skybox
from shvis.shading.display import DisplayState

MODES = ["sh_ao", "sh", "bent", "ao", "band_1", "coeff_6", "cpu_reference"]


def test_lobe_y32(plotter, verify_image_cache):
    add_lobe(plotter, basis_lobe(3, 2))
    plotter.view_isometric()
    plotter.show()


def test_baked_blob_under_synthetic_sky(plotter, baked_blobs, verify_image_cache):
    env = S.sun_sky().to_environment(256)
    Skybox(plotter, env, DisplayState(exposure=-3.0))
    add_sh_mesh(plotter, baked_blobs[4], env.project(4), exposure=-3.0)
    set_view(plotter, baked_blobs[4], "iso")
    plotter.show()


@pytest.mark.parametrize("mode", MODES)
def test_display_mode(plotter, baked_blobs, verify_image_cache, mode):
    env = S.sun_sky().to_environment(128)
    signed = mode.startswith(("band", "coeff"))  # diverging map at its own scale
    ctrl = add_sh_mesh(plotter, baked_blobs[4], env.project(4), exposure=0.0 if signed else -4.0)
    ctrl.set_display(mode=mode.replace("_1", ":1").replace("_6", ":6") if signed else mode)
    set_view(plotter, baked_blobs[4], "+z")
    assert np.asarray(plotter.screenshot()).mean() > 1
    plotter.show()
