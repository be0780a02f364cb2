"""Irradiance from SH (Ramamoorthi-Hanrahan 2001) and its brute-force reference.

``E(n) = int L(w) max(0, n . w) dw`` (W m^-2 sr^-1 x sr, i.e. in radiance units times sr).
In SH: ``E_lm = A_l L_lm`` with ``A_l = sqrt(4 pi / (2l+1)) z_l`` of the clamped cosine
(pi, 2 pi / 3, pi / 4, 0, -pi / 24, ...).
"""

from __future__ import annotations

import numpy as np

from shvis.lighting.environment import Environment
from shvis.lighting.tonemap import REC709
from shvis.sh import clamped_cosine_zh, convolve_zonal, reconstruct
from shvis.sh.conventions import check_coeffs, check_dirs, lmax_of
from shvis.sh.sampling import sample_sphere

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


#: Photographic key: the scene's log-average luminance is exposed to middle grey.
KEY_VALUE = 0.18
#: Normals the key is metered over (spherical Fibonacci, every direction alike).
METER_NORMALS = 2048


def auto_exposure(
    light: np.ndarray, albedo: float | tuple[float, float, float] = 0.8, key: float = KEY_VALUE
) -> float:
    """Exposure (stops) that meters a diffuse surface under ``light`` to ``key``.

    Like a camera's averaging meter, on what the scene will show: the outgoing radiance
    ``B(n) = albedo E(n) / pi`` of a diffuse surface facing each of
    :data:`METER_NORMALS` directions (``E`` from the light's bands up to 2, which hold
    over 99 % of a diffuse surface's irradiance), its Rec. 709 luminance ``Y``, the
    log-average ``exp(mean(ln(1e-6 + Y)))`` (Reinhard et al. 2002's key), and
    ``log2(key / log-average)``. ``light``: radiance coefficients (n^2, 3) of the
    world-frame environment; ``albedo`` one value or RGB. A black environment gives 0.
    """
    c = check_coeffs(light)
    low = c[: min(9, c.shape[0])]
    normals, _ = sample_sphere("fibonacci", METER_NORMALS)
    radiance = np.asarray(albedo) * np.maximum(irradiance_from_sh(low, normals), 0.0) / np.pi
    luminance = radiance @ REC709
    if not np.any(luminance > 0):
        return 0.0
    log_average = float(np.exp(np.mean(np.log(1e-6 + luminance))))
    return float(np.log2(key / log_average))
