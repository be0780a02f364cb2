"""The image thresholds in use reject a 10 % change of exposure or tone curve.

Each changed picture is the GPU path's; the oracle is its independent CPU reference
(``cpu_reference``: numpy shading and the Python tonemap drawn as vertex colours) of the
unchanged state. Both thresholds are held to it: the GPU-vs-CPU bound of ``gpu_matches_cpu``
and the cached-image bound of ``verify_image_cache`` (``REGRESSION_ERROR``).
"""

import math

import numpy as np
import pytest
import pyvista as pv

from shvis.lighting import synthetic as S
from shvis.lighting.tonemap import CameraResponse
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from tests.render.conftest import (
    MEAN_GREY_LEVELS,
    REGRESSION_ERROR,
    WORST_GREY_LEVELS,
    image_diff,
    shot,
)

#: The scene of test_regression.py's display modes.
EXPOSURE = -4.0


def srgb_decode(y):
    """Inverse of the sRGB encoding (IEC 61966-2-1), written here from the standard."""
    return np.where(y <= 0.04045, y / 12.92, ((y + 0.055) / 1.055) ** 2.4)


def scaled_reinhard(scale, k=256):
    """A camera response whose curve is ``scale`` times sRGB(Reinhard ``x / (1 + x)``).

    Pixel value ``z`` is reached at the radiance where ``scale * srgb(x / (1 + x)) = z / (K-1)``:
    ``x = u / (1 - u)`` with ``u = srgb_decode(z / (K-1) / scale)`` (values out of reach
    saturate at the top of the curve).
    """
    y = np.minimum(np.arange(k) / (k - 1) / scale, 1.0 - 1e-6)
    u = srgb_decode(y)
    g = np.log(np.maximum(u / (1.0 - u), 1e-12))
    return CameraResponse(np.repeat(g[:, None], 3, axis=1), name=f"reinhard x {scale}")


@pytest.fixture
def scene(plotter, baked_blobs):
    """The GPU controller of test_display_mode's scene and the CPU reference of its state."""
    env = S.sun_sky().to_environment(128)
    ctrl = add_sh_mesh(plotter, baked_blobs[4], env.project(4), exposure=EXPOSURE)
    set_view(plotter, baked_blobs[4], "+z")
    ctrl.set_display(mode="cpu_reference")
    cpu = shot(plotter)
    ctrl.set_display(mode="sh_ao")
    return ctrl, cpu


def gpu_picture(plotter, ctrl, **change):
    ctrl.set_display(mode="sh_ao", **change)
    return shot(plotter)


def regression_error(picture, reference):
    """pytest-pyvista's measure of a picture against a cached one (pyvista.compare_images)."""
    return pv.compare_images(np.ascontiguousarray(picture), np.ascontiguousarray(reference))


def test_the_unchanged_gpu_picture_passes_both_thresholds(plotter, scene):
    ctrl, cpu = scene
    gpu = gpu_picture(plotter, ctrl)
    assert gpu.mean() > 10  # something is drawn
    mean, worst = image_diff(gpu, cpu)
    assert mean <= MEAN_GREY_LEVELS and worst <= WORST_GREY_LEVELS, (mean, worst)
    assert regression_error(gpu, cpu) <= REGRESSION_ERROR
    # the curve as a response LUT at scale 1 is the same picture: what the scaled ones change
    # below is the curve, not the LUT path
    same_curve = gpu_picture(plotter, ctrl, response=scaled_reinhard(1.0))
    assert regression_error(same_curve, cpu) <= REGRESSION_ERROR


@pytest.mark.parametrize(
    "change",
    [
        {"exposure": EXPOSURE + math.log2(1.1)},
        {"exposure": EXPOSURE - math.log2(1.1)},
        {"response": scaled_reinhard(0.9)},
        {"response": scaled_reinhard(1.1)},
    ],
    ids=["exposure x1.1", "exposure /1.1", "tone curve x0.9", "tone curve x1.1"],
)
def test_a_ten_percent_change_fails_both_thresholds(plotter, scene, change):
    ctrl, cpu = scene
    changed = gpu_picture(plotter, ctrl, **change)
    mean, worst = image_diff(changed, cpu)
    assert mean > MEAN_GREY_LEVELS and worst > WORST_GREY_LEVELS, (mean, worst)
    assert regression_error(changed, cpu) > REGRESSION_ERROR
