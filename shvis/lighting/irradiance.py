"""Irradiance from SH (Ramamoorthi-Hanrahan 2001) and its brute-force reference.

``E(n) = int L(w) max(0, n . w) dw`` (W m^-2 sr^-1 x sr, i.e. in radiance units times sr).
In SH: ``E_lm = A_l L_lm`` with ``A_l = sqrt(4 pi / (2l+1)) z_l`` of the clamped cosine
(pi, 2 pi / 3, pi / 4, 0, -pi / 24, ...).
"""

from __future__ import annotations

import numpy as np

from shvis.lighting.environment import Environment
from shvis.sh import clamped_cosine_zh, convolve_zonal, reconstruct
from shvis.sh.conventions import check_coeffs, check_dirs, lmax_of

#: Normals per chunk in the brute-force sum (bounds the texels x normals block).
REFERENCE_CHUNK = 16


def irradiance_sh(light: np.ndarray) -> np.ndarray:
    """SH coefficients of irradiance (n^2, C) from radiance coefficients (n^2, C)."""
    c = check_coeffs(light)
    return convolve_zonal(c, clamped_cosine_zh(lmax_of(c.shape[0])))


def irradiance_from_sh(light: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Irradiance (N, C) at unit normals (N, 3) from radiance coefficients (n^2, C)."""
    return reconstruct(irradiance_sh(light), normals)


def irradiance_reference(
    env: Environment, normals: np.ndarray, max_texels: int | None = None
) -> np.ndarray:
    """Brute force: ``sum_t L_t max(0, n . d_t) Omega_t`` over every texel: (N, 3).

    Parameters
    ----------
    env : Environment
        Summed at full resolution, every texel with its exact solid angle.
    normals : (N, 3) array_like
        World-frame unit normals.
    max_texels : int, optional
        Refuse maps with more texels than this (a guard for interactive callers).
    """
    n = check_dirs(normals, "normals")
    dirs, omega, rgb = env.texels()
    if max_texels is not None and len(dirs) > max_texels:
        raise ValueError(f"{env.source}: {len(dirs)} texels exceed max_texels={max_texels}")
    weighted = (rgb * omega[:, None]).astype(np.float64)
    out = np.empty((len(n), 3))
    for s in range(0, len(n), REFERENCE_CHUNK):
        cosines = np.maximum(0.0, dirs @ n[s : s + REFERENCE_CHUNK].T)  # (M, chunk)
        out[s : s + REFERENCE_CHUNK] = cosines.T @ weighted
    return out
