"""The error of a model against the ray-traced reference, and the error view's colours.

Errors are relative: per vertex, the model's irradiance error (RGB averaged) over the mean
reference irradiance of all vertices, with the reference's own noise taken out in
quadrature (:func:`relative_error`). A fraction: 0.01 = 1 %.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps

from shvis.accuracy.reference import ReferenceIrradiance


def relative_error(estimate: np.ndarray, reference: ReferenceIrradiance) -> np.ndarray:
    """Per-vertex error (V,) of ``estimate`` (V, 3) relative to the reference's mean.

    ``sqrt(max(0, (E - E_ref)^2 - stderr^2))`` averaged over RGB -- the reference's own
    noise taken out in quadrature (``E[(E - E_ref)^2] = (E - E_true)^2 + stderr^2``) --
    divided by the mean reference irradiance over the vertices (so a fully shadowed vertex
    counts by its absolute error instead of dividing by zero). The same measure
    :func:`shvis.accuracy.plan.plan` chooses models by.
    """
    squared = (np.asarray(estimate, float) - reference.irradiance) ** 2 - reference.stderr**2
    scale = max(float(reference.irradiance.mean()), 1e-300)
    return np.sqrt(np.maximum(squared, 0.0)).mean(axis=1) / scale


#: Tops the error colour scale may take (fractions): the first at or above the p99.
ERROR_SCALE_TOPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
#: The colour map of the ``error`` mode (perceptually uniform, dark = small error).
ERROR_COLORMAP = "magma"


def error_scale_top(errors: np.ndarray) -> float:
    """The top of the ``error`` colour scale: the first of :data:`ERROR_SCALE_TOPS` >= p99."""
    p99 = float(np.percentile(errors, 99)) if len(errors) else 0.0
    return next((top for top in ERROR_SCALE_TOPS if top >= p99), ERROR_SCALE_TOPS[-1])


def error_colors(errors: np.ndarray, top: float) -> np.ndarray:
    """Display colours (N, 3) in [0, 1] of relative errors on ``[0, top]`` (clipped)."""
    t = np.clip(np.asarray(errors, dtype=np.float64) / top, 0.0, 1.0)
    return colormaps[ERROR_COLORMAP](t)[:, :3]
