"""The error of a model against the ray-traced reference, and the error view's colours.

Errors are relative fractions (0.01 = 1 %), per vertex, of the model's irradiance error
(RGB averaged) with the reference's own noise taken out by deconvolution
(:func:`shvis.accuracy.noise.noise_free_magnitude`: the posterior mean of the error's
magnitude under a prior fitted to every vertex at once), by either
:class:`~shvis.accuracy.metric.Metric`: ``mean`` (:func:`relative_error`, over the mean
reference irradiance) or ``vertex`` (:func:`vertex_relative_error`, over the vertex's own,
floored). :func:`quantile_interval` bounds a percentile of either from a subsample;
:func:`below_reference_noise` says on how many vertices the reference cannot tell the error from its
own noise, which :func:`error_colors` draws in :data:`BELOW_NOISE_COLOR`.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib import colormaps
from scipy.stats import binom

from shvis.accuracy.metric import VERTEX_FLOOR, Metric
from shvis.accuracy.noise import below_noise, noise_free_magnitude
from shvis.accuracy.reference import ReferenceIrradiance


def _noise_free_deviation(estimate: np.ndarray, reference: ReferenceIrradiance) -> np.ndarray:
    """Per-vertex ``E[|E - E_true|]`` given the reference and its stderr, RGB averaged (V,)."""
    deviation = np.asarray(estimate, float) - reference.irradiance
    return noise_free_magnitude(deviation, reference.stderr).mean(axis=1)


def relative_error(estimate: np.ndarray, reference: ReferenceIrradiance) -> np.ndarray:
    """Per-vertex error (V,) of ``estimate`` (V, 3) relative to the reference's mean.

    The magnitude of ``E - E_true`` behind ``E - E_ref = (E - E_true) + noise``
    (:func:`~shvis.accuracy.noise.noise_free_magnitude`, per channel, then averaged over
    RGB; ``|E - E_ref|`` where the stderr is 0), divided by the mean reference irradiance
    over the vertices (so a fully shadowed vertex counts by its absolute error instead of
    dividing by zero). Its mean over the vertices estimates the mean true error even where
    the reference's noise is larger than the error. The same measure
    :func:`shvis.accuracy.plan.plan` chooses models by.
    """
    return _over_mean(_noise_free_deviation(estimate, reference), reference)


def vertex_relative_error(
    estimate: np.ndarray, reference: ReferenceIrradiance, floor: float = VERTEX_FLOOR
) -> np.ndarray:
    """Per-vertex error (V,) of ``estimate`` (V, 3) relative to each vertex's own reference.

    The deviation of :func:`relative_error` (noise taken out) divided by the vertex's
    reference irradiance (RGB averaged), floored at ``floor`` times the mean over the
    vertices: a vertex in shadow shows its error as the eye sees it there.
    """
    return _over_own(_noise_free_deviation(estimate, reference), reference, floor)


def both_relative_errors(
    estimate: np.ndarray, reference: ReferenceIrradiance
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`relative_error` and :func:`vertex_relative_error`, each (V,), at once.

    One deconvolution of the reference's noise (the costly step) serves both.
    """
    deviation = _noise_free_deviation(estimate, reference)
    return _over_mean(deviation, reference), _over_own(deviation, reference, VERTEX_FLOOR)


def _over_mean(deviation: np.ndarray, reference: ReferenceIrradiance) -> np.ndarray:
    return deviation / max(float(reference.irradiance.mean()), 1e-300)


def _over_own(deviation: np.ndarray, reference: ReferenceIrradiance, floor: float) -> np.ndarray:
    own = reference.irradiance.mean(axis=1)
    scale = np.maximum(own, floor * max(float(own.mean()), 1e-300))
    return deviation / np.maximum(scale, 1e-300)


def metric_error(
    metric: Metric | str, estimate: np.ndarray, reference: ReferenceIrradiance
) -> np.ndarray:
    """Per-vertex errors (V,) of ``estimate`` by ``metric``."""
    if Metric(metric) is Metric.VERTEX:
        return vertex_relative_error(estimate, reference)
    return relative_error(estimate, reference)


def below_reference_noise(estimate: np.ndarray, reference: ReferenceIrradiance) -> np.ndarray:
    """Vertices (V,) where the reference cannot tell ``estimate``'s error from its noise.

    ``|E - E_ref|`` (RGB mean) within :data:`~shvis.accuracy.noise.NOISE_SIGMAS` standard
    errors (:func:`~shvis.accuracy.noise.below_noise`); ``.mean()`` is their share.
    """
    return below_noise(np.asarray(estimate, float) - reference.irradiance, reference.stderr)


def quantile_interval(
    values: np.ndarray, q: float = 0.99, level: float = 0.95
) -> tuple[float, float]:
    """A distribution-free ``level`` confidence interval of the ``q``-quantile of ``values``.

    Order statistics: the population's q-quantile lies between the sorted sample's ranks
    ``lo`` and ``hi`` with probability >= ``level``, the count of samples below it being
    Binomial(n, q). ``hi`` is ``inf`` when no rank of the sample reaches that far (n too
    small for the tail: 256 samples cannot bound a p99 from above), ``lo`` is 0 likewise.
    """
    x = np.sort(np.asarray(values, dtype=np.float64))
    n = len(x)
    if n == 0:
        return 0.0, math.inf
    tail = (1.0 - level) / 2.0
    lo_rank = int(binom.ppf(tail, n, q))  # P(count <= lo_rank - 1) < tail
    hi_rank = int(binom.ppf(1.0 - tail, n, q)) + 1
    lo = float(x[lo_rank - 1]) if lo_rank >= 1 else 0.0
    hi = float(x[hi_rank - 1]) if hi_rank <= n else math.inf
    return lo, hi


#: Tops the error colour scale may take (fractions): the first at or above the p99.
ERROR_SCALE_TOPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
#: The colour map of the ``error`` mode (perceptually uniform, dark = small error).
ERROR_COLORMAP = "magma"
#: The colour of a vertex whose error is below the reference's noise (a teal no point of
#: magma comes near: magma runs black, purple, red, orange, pale yellow).
BELOW_NOISE_COLOR = (0.0, 0.62, 0.62)
#: The legend's words for it.
BELOW_NOISE_LABEL = "below the reference's noise"


def error_scale_top(errors: np.ndarray) -> float:
    """The top of the ``error`` colour scale: the first of :data:`ERROR_SCALE_TOPS` >= p99."""
    p99 = float(np.percentile(errors, 99)) if len(errors) else 0.0
    return next((top for top in ERROR_SCALE_TOPS if top >= p99), ERROR_SCALE_TOPS[-1])


def error_colors(errors: np.ndarray, top: float, below: np.ndarray | None = None) -> np.ndarray:
    """Display colours (N, 3) in [0, 1] of relative errors on ``[0, top]`` (clipped).

    ``below`` (N,) bool: vertices below the reference's noise, drawn in
    :data:`BELOW_NOISE_COLOR` whatever their error.
    """
    t = np.clip(np.asarray(errors, dtype=np.float64) / top, 0.0, 1.0)
    colours = colormaps[ERROR_COLORMAP](t)[:, :3]
    if below is not None:
        colours[np.asarray(below, dtype=bool)] = BELOW_NOISE_COLOR
    return colours
