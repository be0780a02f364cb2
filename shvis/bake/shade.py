"""CPU reference shading: the per-vertex dot product the GPU shader computes.

``c = albedo * (T . L) * AO^k`` per vertex and channel, with ``k = 1`` for unshadowed
transfer modulated by ambient occlusion (the thesis' combination) and ``k = 0`` when T is
already shadowed (visibility is inside T; multiplying again would count it twice).
"""

from __future__ import annotations

import warnings

import numpy as np
import pyvista as pv

from shvis.sh.conventions import check_coeffs, lmax_of


class LmaxWarning(UserWarning):
    """Transfer and light had different band limits; the longer was truncated."""


def default_ao_exponent(mesh: pv.PolyData) -> float:
    """1 for unshadowed bakes (AO modulates), 0 for shadowed/interreflected ones."""
    mode = str(mesh.field_data["bake_mode"][0]) if "bake_mode" in mesh.field_data else "shadowed"
    return 1.0 if mode == "unshadowed" else 0.0


def shade(
    mesh: pv.PolyData,
    light: np.ndarray,
    albedo=1.0,
    ao_exponent: float | None = None,
    lmax: int | None = None,
) -> np.ndarray:
    """Exitant radiance (N, 3) float64 of every vertex under world-frame light (n^2, 3).

    ``albedo`` is a scalar or RGB triple; ``lmax`` (default: the smaller of the two band
    limits) truncates both transfer and light. Mismatched band limits warn once.
    """
    if "sh_transfer" not in mesh.point_data:
        raise ValueError("mesh has no 'sh_transfer': bake it first (shvis.bake.bake)")
    transfer = np.asarray(mesh.point_data["sh_transfer"], dtype=np.float64)
    light = check_coeffs(light)
    lt, ll = lmax_of(transfer.shape[1]), lmax_of(light.shape[0])
    use = min(lt, ll) if lmax is None else lmax
    if use > min(lt, ll):
        raise ValueError(f"lmax {use} exceeds the bake ({lt}) or the light ({ll})")
    if lmax is None and lt != ll:
        warnings.warn(
            f"transfer has lmax {lt}, light lmax {ll}: using {use}", LmaxWarning, stacklevel=2
        )
    n = (use + 1) ** 2
    radiance = transfer[:, :n] @ (light[:n] if light.ndim == 2 else light[:n, None])
    k = default_ao_exponent(mesh) if ao_exponent is None else ao_exponent
    if k:
        radiance *= np.asarray(mesh.point_data["ao"], dtype=np.float64)[:, None] ** k
    return radiance * np.broadcast_to(np.asarray(albedo, dtype=np.float64), (3,))
