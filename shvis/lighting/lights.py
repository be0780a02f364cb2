"""Small bright sources out of an environment map: suns, lamps, windows as directional lights.

:func:`extract_lights` splits an environment into :class:`DirectionalLight` s and a
``residual`` environment, so that pure SH need only carry the broad light (thesis 2.3 and
6.1.2's feature extraction; the lights are for shadowed analytic lighting).

The rule, on the lat-long image (a cube map is converted first):

1. Luminance ``Y`` (Rec. 709) per texel and its solid angle ``Omega``. The *threshold* is
   ``factor x`` the solid-angle-weighted median luminance of the map (default 20x: a texel
   twenty times the typical sky), so it follows the map's own statistics and not its units.
2. Texels above it form connected components (8-neighbour), with the longitude seam
   wrapped (column 0 touches column W-1) and each pole row one point (all of row 0 touch,
   all of row H-1 touch).
3. Per component, the *fill* is the median radiance (per channel) of the ring of texels
   within two texels of it that are not themselves above the threshold -- what the sky
   around the source looks like. The light carries the excess ``irradiance = sum (L -
   fill) Omega`` (RGB, W m^-2: a surface facing it unshadowed gets ``irradiance max(0,
   n . d)``), ``direction`` the unit mean of the texel directions weighted by their excess
   luminance, ``radius`` the angular radius of a disc of the component's solid angle; the
   residual holds ``fill`` there. So ``residual + lights`` holds exactly the flux of the map.
4. The ``max_lights`` brightest components by excess flux become lights; the others stay
   in the residual.
5. Ringing: :meth:`LightSplit.residual_sh` is the residual's projection, windowed by the
   weakest Lanczos window under which the *irradiance* it gives (the clamped-cosine
   convolution: what every diffuse picture shows) is non-negative everywhere
   (:func:`shvis.sh.windowing.dering` of the irradiance coefficients, the same per-band
   factors applied to the radiance). Without ringing it is the plain projection. Not the
   radiance: a residual still holding lamps beyond ``max_lights`` rings in radiance at
   any lmax, and windowing that away blurred the night scene of ``shvis bench accuracy``
   from 0.54 % to 7.3 % irradiance error at lmax 8; its irradiance stays positive.

Directions are in the world frame (the environment's orientation applied), so lights and
residual turn together: ``split.rotated(R)`` = the split of ``env.rotated(R)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.irradiance import irradiance_sh
from shvis.lighting.tonemap import REC709
from shvis.sh.windowing import apply_window, dering

#: Threshold = this many times the solid-angle-weighted median luminance.
THRESHOLD_FACTOR = 20.0
#: Width (texels) of the ring the fill is taken from.
RING_TEXELS = 2


@dataclass(frozen=True, eq=False)  # arrays inside: compare fields explicitly
class DirectionalLight:
    """A small source seen from afar.

    ``direction``: unit world vector towards it; ``radius``: angular radius (radians);
    ``irradiance``: RGB ``int L dw`` over the source, above the sky around it.
    """

    direction: np.ndarray
    radius: float
    irradiance: np.ndarray

    def rotated(self, R: np.ndarray) -> DirectionalLight:
        """The light turned by the rotation ``R`` (world frame)."""
        return replace(self, direction=np.asarray(R, float) @ self.direction)

    def irradiance_at(self, normals: np.ndarray) -> np.ndarray:
        """Unshadowed irradiance (N, 3) on surfaces with unit ``normals`` (N, 3)."""
        cosine = np.maximum(np.asarray(normals, float) @ self.direction, 0.0)
        return cosine[:, None] * self.irradiance[None, :]


@dataclass(frozen=True)
class LightSplit:
    """An environment as directional lights plus the residual environment."""

    lights: tuple[DirectionalLight, ...]
    residual: Environment
    threshold: float = field(default=0.0)  # the luminance threshold used

    def residual_sh(self, lmax: int) -> np.ndarray:
        """World-frame SH (n^2, 3) of the residual, de-rung (module docstring, rule 5)."""
        coeffs = self.residual.project(lmax)
        factors = dering(irradiance_sh(coeffs)).factors
        return apply_window(coeffs, factors)

    def rotated(self, R: np.ndarray) -> LightSplit:
        """Lights and residual turned together by ``R``."""
        return replace(
            self,
            lights=tuple(light.rotated(R) for light in self.lights),
            residual=self.residual.rotated(R),
        )


def extract_lights(
    env: Environment, max_lights: int = 8, factor: float = THRESHOLD_FACTOR
) -> LightSplit:
    """Split ``env`` into at most ``max_lights`` directional lights and a residual.

    See the module docstring for the rule. A map without texels above the threshold
    gives no lights and a residual equal to the map.
    """
    if max_lights < 0:
        raise ValueError(f"max_lights must be >= 0, got {max_lights}")
    if factor <= 1:
        raise ValueError(f"factor must be > 1, got {factor}")
    latlong = env.to_latlong() if env.kind == "cube" else env
    image = np.asarray(latlong.data, dtype=np.float64)
    h, w, _ = image.shape
    omega = np.repeat(latlong_row_solid_angles(h, w)[:, None], w, axis=1)
    luminance = image @ REC709
    threshold = factor * _weighted_median(luminance.ravel(), omega.ravel())
    bright = luminance > threshold
    labels, count = _sphere_components(bright)
    residual = image.copy()
    found = []
    dirs = latlong_directions(h, w)
    flux = np.bincount(labels[bright], weights=(luminance * omega)[bright], minlength=count)
    candidates = np.argsort(-flux)[: 4 * max_lights]  # the fill is only worth it for these
    boxes = ndimage.find_objects(labels + 1)
    for label in candidates:
        rows, cols = boxes[label]
        rows = slice(max(rows.start - RING_TEXELS, 0), min(rows.stop + RING_TEXELS, h))
        cols = slice(max(cols.start - RING_TEXELS, 0), min(cols.stop + RING_TEXELS, w))
        inside = np.zeros_like(bright)
        inside[rows, cols] = labels[rows, cols] == label
        ring = np.zeros_like(bright)
        ring[rows, cols] = ndimage.binary_dilation(inside[rows, cols], iterations=RING_TEXELS)
        ring &= ~bright
        fill = np.median(image[ring], axis=0) if ring.any() else np.zeros(3)
        excess = np.maximum(image[inside] - fill, 0.0)
        irradiance = (excess * omega[inside][:, None]).sum(axis=0)
        weight = (excess @ REC709) * omega[inside]
        mean = (dirs[inside] * weight[:, None]).sum(axis=0)
        if not np.any(mean):
            continue
        solid_angle = float(omega[inside].sum())
        radius = float(np.arccos(1.0 - solid_angle / (2.0 * np.pi)))
        found.append((float(irradiance @ REC709), inside, fill, mean, radius, irradiance))
    found.sort(key=lambda item: -item[0])
    lights = []
    for _, inside, fill, mean, radius, irradiance in found[:max_lights]:
        residual[inside] = np.minimum(residual[inside], fill)
        direction = latlong.orientation @ (mean / np.linalg.norm(mean))
        lights.append(DirectionalLight(direction, radius, irradiance))
    rest = Environment(
        "latlong",
        residual.astype(np.float32),
        latlong.orientation,
        f"{env.source} (residual of {len(lights)} lights)",
    )
    return LightSplit(tuple(lights), rest, float(threshold))


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cumulative, 0.5 * cumulative[-1])])


def _sphere_components(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """8-connected components of a lat-long mask on the sphere: (labels, count), -1 outside.

    Components touching across the longitude seam or sharing a pole row are one.
    """
    labels, count = ndimage.label(mask, structure=np.ones((3, 3), bool))
    if count == 0:
        return labels - 1, 0
    pairs = []
    left, right = labels[:, 0], labels[:, -1]
    for shift in (-1, 0, 1):  # 8-neighbours across the seam
        shifted = np.roll(right, shift)
        both = (left > 0) & (shifted > 0)
        if shift:
            both[0 if shift == 1 else -1] = False  # no wrap from one pole to the other
        pairs.append(np.stack([left[both], shifted[both]], axis=1))
    for row in (labels[0], labels[-1]):  # a pole row is one point
        present = np.unique(row[row > 0])
        if len(present) > 1:
            pairs.append(np.stack([present[:-1], present[1:]], axis=1))
    pairs = np.concatenate(pairs) if pairs else np.zeros((0, 2), int)
    graph = coo_matrix(
        (np.ones(len(pairs)), (pairs[:, 0] - 1, pairs[:, 1] - 1)), shape=(count, count)
    )
    merged_count, merged = connected_components(graph, directed=False)
    out = np.where(labels > 0, merged[np.maximum(labels - 1, 0)], -1)
    return out, int(merged_count)
