"""Shared fixtures for the offscreen rendering tests (real VTK + Mesa EGL)."""

import numpy as np
import pytest

from shvis.bake import bake
from shvis.mesh import generate as G
from shvis.render.offscreen import offscreen_plotter

SIZE = (240, 240)


@pytest.fixture
def plotter():
    p = offscreen_plotter(SIZE)
    p.set_background("black")
    yield p
    p.close()


@pytest.fixture(scope="session")
def blob_mesh():
    return G.blob(4000, seed=1)


@pytest.fixture(scope="session")
def baked_blobs(blob_mesh):
    """Shadowed bakes of one blob at every lmax the tests use (64 rays: fast, not noisy)."""
    return {lmax: bake(blob_mesh, lmax, "shadowed", 64) for lmax in (2, 4, 6, 10)}


def image_diff(a, b):
    d = np.abs(np.asarray(a, int) - np.asarray(b, int))
    return d.mean(), d.max()


def shot(plotter):
    """Render, then grab: pyvista's screenshot renders by itself only the first time."""
    plotter.render()
    return plotter.screenshot()


#: GPU against CPU pictures: one grey level at worst. Not zero: the CPU reference rounds each
#: vertex's colour to 8 bits before VTK interpolates it over the triangle, the shader
#: interpolates its float colour and rounds once per pixel -- up to half a level apart
#: before the framebuffer's own rounding, so one level at most (llvmpipe measured 1,
#: differing pixels about 2-9 % of the picture, mean 0.02-0.06).
WORST_GREY_LEVELS = 1
MEAN_GREY_LEVELS = 0.1


def gpu_matches_cpu(plotter, ctrl, mean_max=MEAN_GREY_LEVELS, worst_max=WORST_GREY_LEVELS):
    """The ``sh_ao`` picture and its ``cpu_reference`` picture agree; returns the GPU one.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The offscreen plotter ``ctrl`` draws in.
    ctrl : SHMeshController
        The mesh compared; left in ``sh_ao``.
    mean_max, worst_max : float
        Bounds on the mean and the largest absolute difference in grey levels (0-255),
        over every pixel and channel.

    Returns
    -------
    numpy.ndarray
        The GPU picture (H, W, 3) uint8.
    """
    ctrl.set_display(mode="sh_ao")
    gpu = shot(plotter)
    ctrl.set_display(mode="cpu_reference")
    cpu = shot(plotter)
    mean, worst = image_diff(gpu, cpu)
    assert mean <= mean_max and worst <= worst_max, (mean, worst)
    ctrl.set_display(mode="sh_ao")
    return gpu


#: Image regression against the cached PNGs (tests/render/image_cache), in pytest-pyvista's
#: measure: ``pyvista.compare_images``, VTK's ``vtkImageDifference`` error with threshold 1 --
#: about the sum over pixels of the channel differences above one grey level, over 3 x 255,
#: so it grows with the picture (all are ``SIZE`` here). Its own defaults (fail at 500, warn
#: at 200) passed a 10 % change of exposure (122-126 on the ``sh_ao`` scene) and of the tone
#: curve (371), and had hidden 35-52 in cached pictures made before the complement
#: estimator took the ray noise out of the bakes. The independent rendering sets the floor:
#: the GPU and CPU-reference pictures of one state measure 0.0 (they differ by one level at
#: most, which the measure ignores); tests/render/test_thresholds.py shows that and the
#: 10 % changes failing. Fail at a third of the smallest change, warn at a tenth of it,
#: leaving room for another Mesa's rasterisation of the same picture.
REGRESSION_ERROR = 40.0
REGRESSION_WARNING = 10.0


@pytest.fixture
def verify_image_cache(verify_image_cache):
    """pytest-pyvista's cached-image check, with :data:`REGRESSION_ERROR` and its warning."""
    verify_image_cache.error_value = REGRESSION_ERROR
    verify_image_cache.warning_value = REGRESSION_WARNING
    return verify_image_cache
