"""Debevec's median-cut light extraction (2005): the baseline of :func:`extract_lights`.

``shvis bench env`` charts the two against each other.

The whole lat-long map becomes ``2^k`` directional lights of equal energy: starting from
the full image, every region is cut in two across its longer side (the width measured
along the sphere, i.e. times ``sin(theta)`` at the region's middle row) where the
luminance-times-solid-angle energy halves; after ``k`` rounds each region is one light at
its energy centroid carrying the region's whole RGB flux ``sum L Omega``. No residual: the
lights are the map.
"""

from __future__ import annotations

import numpy as np

from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_row_solid_angles
from shvis.lighting.lights import DirectionalLight
from shvis.lighting.tonemap import REC709


def median_cut_lights(env: Environment, rounds: int) -> tuple[DirectionalLight, ...]:
    """``2^rounds`` lights of (nearly) equal energy covering the whole map."""
    if not 0 <= rounds <= 12:
        raise ValueError(f"rounds must be in [0, 12], got {rounds}")
    latlong = env.to_latlong() if env.kind == "cube" else env
    image = np.asarray(latlong.data, dtype=np.float64)
    h, w, _ = image.shape
    omega = latlong_row_solid_angles(h, w)[:, None]
    energy = (image @ REC709) * omega  # (H, W)
    regions = [(0, h, 0, w)]
    for _ in range(rounds):
        regions = [part for region in regions for part in _cut(energy, region, h)]
    lights = []
    theta = (np.arange(h) + 0.5) * np.pi / h
    u = (np.arange(w) + 0.5) / w
    for r0, r1, c0, c1 in regions:
        e = energy[r0:r1, c0:c1]
        total = e.sum()
        flux = (image[r0:r1, c0:c1] * omega[r0:r1, :, None]).sum(axis=(0, 1))
        if total > 0:
            row = (e.sum(axis=1) @ theta[r0:r1]) / total
            col = (e.sum(axis=0) @ u[c0:c1]) / total
        else:
            row, col = theta[(r0 + r1 - 1) // 2], u[(c0 + c1 - 1) // 2]
        st, ct = np.sin(row), np.cos(row)  # the lat-long mapping of shvis.lighting.frames
        d = np.array([st * np.sin(2 * np.pi * col), ct, -st * np.cos(2 * np.pi * col)])
        area = float(omega[r0:r1].sum() * (c1 - c0))
        radius = float(np.arccos(np.clip(1.0 - area / (2.0 * np.pi), -1.0, 1.0)))
        lights.append(DirectionalLight(latlong.orientation @ d, radius, flux))
    return tuple(lights)


def _cut(energy: np.ndarray, region, height: int):
    """The region split in two at its energy median, across its longer side on the sphere."""
    r0, r1, c0, c1 = region
    rows, cols = r1 - r0, c1 - c0
    middle = np.sin((0.5 * (r0 + r1)) * np.pi / height)
    along_cols = cols * middle >= rows  # wider than tall on the sphere: cut the columns
    if (along_cols and cols < 2) or (not along_cols and rows < 2):
        along_cols = not along_cols
    if (along_cols and cols < 2) or (not along_cols and rows < 2):
        return [region]  # one texel: nothing to cut
    sums = energy[r0:r1, c0:c1].sum(axis=0 if along_cols else 1)
    cumulative = np.cumsum(sums)
    at = int(np.searchsorted(cumulative, 0.5 * cumulative[-1])) + 1
    at = min(max(at, 1), len(sums) - 1)
    if along_cols:
        return [(r0, r1, c0, c0 + at), (r0, r1, c0 + at, c1)]
    return [(r0, r0 + at, c0, c1), (r0 + at, r1, c0, c1)]
