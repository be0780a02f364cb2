"""How many bands a scene needs: band spectra, error against references, ringing.

``band_spectrum`` is the thesis' figure 3 (energy per coefficient and per band).
``choose_lmax`` walks lmax upward and returns the first whose error against the reference
(brute-force irradiance, or the map's own radiance) is within ``tol``, with the errors
it found, the minimum of the reconstruction (negative: Gibbs ringing) and the weakest
window that removes the ringing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shvis.lighting.environment import Environment
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference, irradiance_sh
from shvis.lighting.tonemap import REC709
from shvis.sh import reconstruct
from shvis.sh.conventions import band_and_order, check_coeffs, check_lmax
from shvis.sh.sampling import sample_sphere
from shvis.sh.windowing import dering

LUMINANCE = REC709  # Rec. 709 weights of linear RGB


@dataclass(frozen=True)
class BandSpectrum:
    """Energy ``|c_i|^2`` (luminance-weighted channels) per coefficient and per band."""

    per_coefficient: np.ndarray
    per_band: np.ndarray

    @property
    def cumulative_fraction(self) -> np.ndarray:
        """Fraction of the total energy in bands 0..l, per l."""
        total = self.per_band.sum()
        return np.cumsum(self.per_band) / total if total > 0 else np.ones_like(self.per_band)


def band_spectrum(light: np.ndarray) -> BandSpectrum:
    """Energy per coefficient and per band of (n^2,) or (n^2, 3) coefficients."""
    c = check_coeffs(light)
    lum = c @ LUMINANCE if c.ndim == 2 else c
    energy = lum**2
    band, _ = band_and_order(len(energy))
    return BandSpectrum(energy, np.bincount(band, weights=energy))


@dataclass(frozen=True)
class LmaxChoice:
    """Result of :func:`choose_lmax` (errors relative to the mean of the reference)."""

    lmax: int
    purpose: str
    tol: float
    mean_error: float
    max_error: float
    reached: bool
    errors: dict[int, tuple[float, float]] = field(default_factory=dict)
    ringing_minimum: float = 0.0
    window: str | None = None
    window_strength: float = 0.0


def choose_lmax(
    env: Environment,
    purpose: str = "irradiance",
    tol: float = 0.01,
    lmax_max: int = 8,
    n_test: int = 256,
) -> LmaxChoice:
    """Smallest lmax whose mean relative error is within ``tol`` (and max within 5 tol).

    Errors are ``|E_sh - E_ref| / mean(E_ref)`` on luminance at ``n_test`` spherical
    Fibonacci directions: irradiance against :func:`irradiance_reference`
    (``purpose="irradiance"``) or the reconstructed radiance against the bilinear map
    (``purpose="radiance"``).
    """
    lmax_max = check_lmax(lmax_max, "lmax_max")
    if purpose not in ("irradiance", "radiance"):
        raise ValueError(f"purpose must be 'irradiance' or 'radiance', got {purpose!r}")
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol}")
    dirs, _ = sample_sphere("fibonacci", n_test)
    if purpose == "irradiance":
        reference = irradiance_reference(env, dirs) @ LUMINANCE
    else:
        reference = env.radiance(dirs) @ LUMINANCE
    scale = max(float(np.mean(reference)), 1e-30)
    light = env.project(lmax_max)
    errors: dict[int, tuple[float, float]] = {}
    chosen = lmax_max
    for lmax in range(lmax_max + 1):
        part = light[: (lmax + 1) ** 2]
        if purpose == "irradiance":
            approx = irradiance_from_sh(part, dirs) @ LUMINANCE
        else:
            approx = reconstruct(part, dirs) @ LUMINANCE
        err = np.abs(approx - reference) / scale
        errors[lmax] = (float(err.mean()), float(err.max()))
        if err.mean() <= tol and err.max() <= 5 * tol:
            chosen = lmax
            break
    mean_err, max_err = errors[chosen]
    coeffs = light[: (chosen + 1) ** 2] @ LUMINANCE
    target = irradiance_sh(coeffs) if purpose == "irradiance" else coeffs
    ring = dering(target, kind="lanczos") if chosen > 0 else None
    return LmaxChoice(
        lmax=chosen,
        purpose=purpose,
        tol=tol,
        mean_error=mean_err,
        max_error=max_err,
        reached=mean_err <= tol and max_err <= 5 * tol,
        errors=errors,
        ringing_minimum=ring.min_before if ring else 0.0,
        window=ring.kind if ring and ring.strength > 0 else None,
        window_strength=ring.strength if ring else 0.0,
    )
