"""Projection of spherical functions onto the SH basis and reconstruction from coefficients.

``coeffs`` arrays are (n,) or (n, C) float64, ``n = (lmax + 1)^2``, laid out by
:func:`shvis.sh.conventions.index`; for light they are linear RGB radiance (C = 3).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shvis.sh.basis import eval_basis
from shvis.sh.conventions import check_coeffs, check_dirs, check_lmax, lmax_of
from shvis.sh.sampling import sample_sphere

#: Directions per chunk, bounding the (chunk, n) basis block in memory.
PROJECTION_CHUNK = 1 << 16


def project(values: np.ndarray, dirs: np.ndarray, weights: np.ndarray, lmax: int) -> np.ndarray:
    """Coefficients ``c_i = sum_k w_k f_k Y_i(d_k)`` of sampled values.

    Parameters
    ----------
    values : (N,) or (N, C) array_like
        Function values at ``dirs``.
    dirs : (N, 3) array_like
        Sample directions (normalised here).
    weights : (N,) array_like
        Quadrature weights, e.g. from :mod:`shvis.sh.sampling`.
    lmax : int
        Highest band.

    Returns
    -------
    (n,) or (n, C) float64 coefficients.
    """
    lmax = check_lmax(lmax)
    d = check_dirs(dirs)
    vals = np.asarray(values, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if vals.shape[0] != d.shape[0] or w.shape != (d.shape[0],):
        raise ValueError(
            f"values {vals.shape}, dirs {d.shape} and weights {w.shape} must share their "
            "first dimension"
        )
    weighted = vals * (w if vals.ndim == 1 else w[:, None])
    out = None
    for start in range(0, d.shape[0], PROJECTION_CHUNK):
        stop = start + PROJECTION_CHUNK
        part = eval_basis(d[start:stop], lmax).T @ weighted[start:stop]
        out = part if out is None else out + part
    return out


def project_function(
    f: Callable[[np.ndarray], np.ndarray],
    lmax: int,
    method: str = "gauss_legendre",
    n: int | None = None,
    seed: int | None = None,
) -> np.ndarray:
    """Project ``f(dirs) -> (N,) or (N, C)`` with a sampling scheme of ``shvis.sh.sampling``.

    ``n`` defaults to the exact product rule for ``method="gauss_legendre"`` (which is then
    exact for functions band-limited to ``lmax``) and to 10 000 samples otherwise.
    """
    lmax = check_lmax(lmax)
    if n is None:
        n = 2 * (lmax + 1) ** 2 if method == "gauss_legendre" else 10_000
    dirs, weights = sample_sphere(method, n, seed)
    return project(f(dirs), dirs, weights, lmax)


def reconstruct(coeffs: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Evaluate ``sum_i c_i Y_i(d)`` at (N, 3) directions: (N,) or (N, C) float64."""
    c = check_coeffs(coeffs)
    lmax = lmax_of(c.shape[0])
    d = check_dirs(dirs)
    parts = [
        eval_basis(d[s : s + PROJECTION_CHUNK], lmax) @ c
        for s in range(0, d.shape[0], PROJECTION_CHUNK)
    ]
    return np.concatenate(parts, axis=0)
