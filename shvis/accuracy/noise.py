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
    flat = out.ravel()
    for members in np.array_split(order, bins):
        flat[noisy[members]] = _posterior_magnitude(x[members], sigma[members])
    return out


def _posterior_magnitude(x: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Posterior mean of ``|e|`` (n,) under one prior fitted to ``|d| = x`` with noise ``sigma``."""
    grid = np.linspace(0.0, float(x.max()), PRIOR_GRID)
    stride = max(1, -(-x.size // FIT_ELEMENTS))
    fit = _likelihood(x[::stride], sigma[::stride], grid)
    weights = np.full(PRIOR_GRID, 1.0 / PRIOR_GRID)
    for _ in range(EM_STEPS):  # w_j <- w_j mean_i(L_ij / sum_k L_ik w_k): the EM step
        weights = weights * (fit.T @ (1.0 / (fit @ weights))) / len(fit)
    posterior = _likelihood(x, sigma, grid) * weights
    return (posterior @ grid) / posterior.sum(axis=1)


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
