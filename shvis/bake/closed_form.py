"""Closed-form (ray-free) unshadowed transfer: ``T = rotate_zonal(clamped_cosine_zh) / pi``.

``T_i(n) = (1/pi) int max(0, n . w) Y_i(w) dw`` at each unit normal ``n`` (N, 3) float64;
zero normals (dead vertices) get zero transfer and AO. Exact for a convex surface.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shvis.bake.bake_arrays import result_array
from shvis.sh import n_coeffs
from shvis.sh.zonal import clamped_cosine_zh, rotate_zonal


def unshadowed_transfer(
    normals: np.ndarray, lmax: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transfer (N, n) float64, AO (N,) and bent normals (N, 3) of an unoccluded surface.

    AO is 1 and the bent normal the normal itself wherever the normal is unit (|n| > 0.5);
    both are 0 at dead vertices.
    """
    valid = np.linalg.norm(normals, axis=1) > 0.5
    transfer = np.zeros((len(normals), n_coeffs(lmax)))
    if valid.any():
        transfer[valid] = rotate_zonal(clamped_cosine_zh(lmax), normals[valid]) / np.pi
    return transfer, valid.astype(float), np.where(valid[:, None], normals, 0.0)


def closed_form_transfer(
    normals: np.ndarray, lmax: int, scratch: Path | str | None, rows: int = 1 << 18
) -> np.ndarray:
    """The unshadowed transfer at every normal, float32, built ``rows`` vertices at a time."""
    out = result_array("transfer", (len(normals), n_coeffs(lmax)), scratch)
    for start in range(0, len(normals), rows):
        out[start : start + rows] = unshadowed_transfer(normals[start : start + rows], lmax)[0]
    return out
