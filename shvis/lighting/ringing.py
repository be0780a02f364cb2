"""Where a band-limited light rings negative: the share of directions whose irradiance < 0.

Truncating a map with a small bright source to lmax bands rings (Gibbs): the irradiance
``E(n)`` of the SH light, before any clamping, is negative on a band of normals facing
away from the source (a delta sun at lmax 2 rings on ``cos theta`` in about
``(-0.824, -0.243)``, 29 % of the sphere: ``1/4 + c/2 + (5/16) P_2(c) < 0``). The display
clamps it to black, so the picture alone does not say a model is wrong there.
:func:`ringing` measures it on the model that is shown: the SH light (the residual's, for a
hybrid) plus the extracted lights' unshadowed irradiance, in luminance (Rec. 709), over
:data:`RINGING_DIRECTIONS` spherical-Fibonacci normals (each standing for the same solid
angle, so the fraction is of the sphere of directions).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shvis.lighting.irradiance import irradiance_from_sh
from shvis.lighting.lights import DirectionalLight
from shvis.lighting.tonemap import REC709
from shvis.sh.conventions import check_coeffs, lmax_of
from shvis.sh.sampling import sample_sphere

#: Normals the fraction is counted on (a 0.02 % step; the fraction's own resolution).
RINGING_DIRECTIONS = 4096


@dataclass(frozen=True)
class Ringing:
    """The share of directions (0..1) whose shown irradiance is negative, at ``lmax``."""

    fraction: float
    lmax: int
    lights: int

    def message(self) -> str | None:
        """What to tell the user, or None when nothing rings.

        E.g. "7.9 % of directions ring negative at lmax 2: try --lights 1 or lmax 4".
        """
        if self.fraction <= 0:
            return None
        tries = [f"lmax {self.lmax + 2}"]
        if not self.lights:
            tries.insert(0, "--lights 1")
        return (
            f"{100 * self.fraction:.1f} % of directions ring negative at lmax {self.lmax}: "
            f"try {' or '.join(tries)}"
        )


def irradiance_luminance(
    sh: np.ndarray, normals: np.ndarray, lights: Sequence[DirectionalLight] = ()
) -> np.ndarray:
    """Unclamped irradiance luminance (N,) at unit ``normals`` (N, 3), world frame.

    ``sh``: radiance coefficients (n^2, 3); ``lights`` add their unshadowed irradiance.
    """
    rgb = irradiance_from_sh(check_coeffs(sh), normals)
    for light in lights:
        rgb = rgb + light.irradiance_at(normals)
    return rgb @ REC709


def ringing(
    sh: np.ndarray,
    lights: Sequence[DirectionalLight] = (),
    count: int = RINGING_DIRECTIONS,
) -> Ringing:
    """The share of directions whose irradiance (SH light + ``lights``) is negative."""
    normals, _ = sample_sphere("fibonacci", count)
    negative = irradiance_luminance(sh, normals, lights) < 0
    return Ringing(float(negative.mean()), lmax_of(np.shape(sh)[0]), len(lights))
