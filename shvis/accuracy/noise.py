"""A model's error seen through a noisy reference: deconvolution of the reference's noise.

The reference (:mod:`shvis.accuracy.reference`) is unbiased with a standard error ``s`` per
vertex and channel, so the observed deviation of a model from it is ``d = e + n``: the
model's true error ``e`` plus Gaussian noise ``n ~ N(0, s^2)``. Taking the noise out per
vertex in quadrature, ``sqrt(max(0, d^2 - s^2))``, overstates a model better than the noise
(measured 1.6-2.8x at ``|e| <~ s / 2``: the clip at 0 keeps every upward fluctuation).

:func:`noise_free_magnitude` is an empirical-Bayes estimate instead: ``|e|`` has a prior
``g`` fitted to all the deviations at once (Kiefer-Wolfowitz nonparametric maximum
likelihood on a grid of magnitudes, ``e = +-g`` equally likely, by EM), one prior per
quantile bin of ``s`` (the noise and the error grow together at bright vertices and shadow
edges), and each element gets its posterior mean ``E[|e| | d, s]``. The mean over elements
estimates the mean ``|e|`` without the clip's bias; where ``s`` is far below ``|d|`` the
posterior mean is ``|d|``, and with ``s = 0`` it is ``|d|`` exactly. Deterministic: the
prior is fitted on every element, or on an evenly strided subset of a large bin.

:func:`below_noise` names the vertices where the reference cannot tell the model's error
from its own noise: ``|d|`` within :data:`NOISE_SIGMAS` standard errors.
"""

from __future__ import annotations

import numpy as np

#: ``|d|`` within this many standard errors: the reference cannot tell the error (about 95 %).
NOISE_SIGMAS = 2.0
#: Quantile bins of the standard error, each with its own prior (fewer for small samples).
PRIOR_BINS = 6
#: Elements per bin at least before another bin is opened.
BIN_MIN_ELEMENTS = 256
#: Grid points of the prior on ``|e|`` (0 to the bin's largest ``|d|``, evenly spaced).
PRIOR_GRID = 64
#: EM steps fitting each prior.
EM_STEPS = 200
#: Elements a prior is fitted on at most (an even stride through a larger bin).
FIT_ELEMENTS = 2048


def noise_free_magnitude(deviation: np.ndarray, stderr: np.ndarray) -> np.ndarray:
    """``E[|e| | d, s]`` element-wise: the true error's magnitude behind ``d = e + N(0, s^2)``.

    ``deviation`` and ``stderr`` of one shape (any units, the same); returns that shape,
    in those units. Elements with ``s = 0`` return ``|d|``.
    """
    d = np.abs(np.asarray(deviation, dtype=np.float64))
    s = np.broadcast_to(np.asarray(stderr, dtype=np.float64), d.shape)
    out = d.copy()
    noisy = np.flatnonzero(s.ravel() > 0)
    if noisy.size == 0:
        return out
    x, sigma = d.ravel()[noisy], s.ravel()[noisy]
    bins = int(np.clip(noisy.size // BIN_MIN_ELEMENTS, 1, PRIOR_BINS))
    order = np.argsort(sigma, kind="stable")
    parts = np.array_split(order, bins)
    flat = out.ravel()
    for members, magnitude in zip(
        parts, _posterior_magnitudes([(x[m], sigma[m]) for m in parts]), strict=True
    ):
        flat[noisy[members]] = magnitude
    return out


def _posterior_magnitudes(bins: list[tuple[np.ndarray, np.ndarray]]) -> list[np.ndarray]:
    """Posterior means of ``|e|`` per bin ``(x, sigma)``, each under its own fitted prior.

    The priors are fitted side by side (one EM step of every bin per step: the same
    arithmetic as one bin at a time, a fraction of the Python overhead); a bin's fit uses
    at most :data:`FIT_ELEMENTS` of its elements (an even stride), padded rows weigh 0.
    """
    grids = [np.linspace(0.0, float(x.max()), PRIOR_GRID) for x, _ in bins]
    fits = []
    for (x, sigma), grid in zip(bins, grids, strict=True):
        stride = max(1, -(-x.size // FIT_ELEMENTS))
        fits.append(_likelihood(x[::stride], sigma[::stride], grid))
    rows = max(len(f) for f in fits)
    stacked = np.ones((len(fits), rows, PRIOR_GRID))
    used = np.zeros((len(fits), rows, 1))
    for b, f in enumerate(fits):
        stacked[b, : len(f)] = f
        used[b, : len(f)] = 1.0
    counts = used.sum(axis=1)  # (B, 1)
    across = stacked.transpose(0, 2, 1)
    weights = np.full((len(fits), PRIOR_GRID, 1), 1.0 / PRIOR_GRID)
    for _ in range(EM_STEPS):  # w_j <- w_j mean_i(L_ij / sum_k L_ik w_k): the EM step
        weights = weights * (across @ (used / (stacked @ weights))) / counts[:, None]
    out = []
    for (x, sigma), grid, w in zip(bins, grids, weights, strict=True):
        posterior = _likelihood(x, sigma, grid) * w[:, 0]
        out.append((posterior @ grid) / posterior.sum(axis=1))
    return out


def _likelihood(x: np.ndarray, sigma: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """``p(d | |e| = g)`` (n, G) for ``e = +-g`` equally likely, each row scaled to max 1."""
    near = -0.5 * ((x[:, None] - grid) / sigma[:, None]) ** 2
    far = -0.5 * ((x[:, None] + grid) / sigma[:, None]) ** 2
    log = np.logaddexp(near, far)
    return np.exp(log - log.max(axis=1, keepdims=True))


def below_noise(deviation: np.ndarray, stderr: np.ndarray) -> np.ndarray:
    """Vertices (V,) whose RGB-mean ``|d|`` is within :data:`NOISE_SIGMAS` RGB-mean ``s``.

    ``deviation`` and ``stderr``: (V, 3). A vertex with ``s = 0`` is never below the noise.
    """
    d = np.abs(np.asarray(deviation, dtype=np.float64).mean(axis=1))
    s = np.asarray(stderr, dtype=np.float64).mean(axis=1)
    return (s > 0) & (d <= NOISE_SIGMAS * s)
