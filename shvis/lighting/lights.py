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

import copy
import heapq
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
THRESHOLD_FACTOR = 10.0
#: Width (texels) of the ring the fill is taken from.
RING_TEXELS = 2
#: Lights carrying less than this share of the map's flux stay in the residual.
MIN_FLUX_SHARE = 0.005
#: A core is the texels at or above this fraction of a component's peak excess luminance...
CORE_LEVEL = 0.1
#: ... split off when it holds at least this share of the component's flux ...
CORE_FLUX = 0.5
#: ... in at most this share of its solid angle.
CORE_AREA = 0.25


GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))
#: Largest angular radius (radians) of one lobe of a light's texels (:func:`texel_lobes`).
LOBE_RADIUS = np.radians(1.5)
#: Most lobes one light is kept as.
MAX_LOBES = 256
#: Texels a disc light (:meth:`DirectionalLight.disc`) is spread over.
DISC_TEXELS = 1024
#: Shadow rays of the narrowest light; :func:`shadow_ray_count` scales them with its spread.
BASE_SHADOW_RAYS = 16
#: A light of this angular radius (radians) or less gets :data:`BASE_SHADOW_RAYS`.
NARROW_RADIUS = np.radians(3.0)
#: Most shadow rays one light gets.
MAX_SHADOW_RAYS = 256


def cone_directions(direction: np.ndarray, radius: float, samples: int) -> np.ndarray:
    """``samples`` unit directions (S, 3) spread evenly over the cone about ``direction``.

    A spherical-Fibonacci spiral in ``cos`` over the cap of half-angle ``radius``: equal
    solid angle each.
    """
    k = np.arange(samples) + 0.5
    cos_t = 1.0 - (1.0 - np.cos(radius)) * k / samples
    sin_t = np.sqrt(np.maximum(1.0 - cos_t**2, 0.0))
    phi = GOLDEN_ANGLE * np.arange(samples)
    d = np.asarray(direction, float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t = np.cross(helper, d)
    t /= np.linalg.norm(t)
    b = np.cross(d, t)
    return (
        sin_t[:, None] * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b) + cos_t[:, None] * d
    )


def texel_groups(
    dirs: np.ndarray, weights: np.ndarray, radius: float = LOBE_RADIUS, most: int = MAX_LOBES
) -> list[np.ndarray]:
    """A light's texels in groups of neighbours, each within ``radius`` of its mean.

    ``dirs`` (T, 3) unit texel directions, ``weights`` (T,) their share of the light's
    flux. The widest group is cut in two at the weighted median of its longest axis until
    every group lies within ``radius`` of its mean direction (or ``most`` groups exist:
    then all are about equally wide). Returned in a fixed order (by first texel).
    """
    dirs = np.asarray(dirs, dtype=np.float64)
    weights = np.asarray(weights, dtype=np.float64)

    def entry(group: np.ndarray) -> tuple[float, int, np.ndarray]:
        mean = weights[group] @ dirs[group]
        norm = np.linalg.norm(mean)
        widest = 1.0 if norm == 0 else float((dirs[group] @ (mean / norm)).min())
        return (widest, int(group.min()), group)  # the widest group first (lowest cosine)

    heap = [entry(np.arange(len(dirs)))]
    while len(heap) < most:
        widest, _, group = heap[0]
        if widest >= np.cos(radius) or len(group) == 1:
            break
        heapq.heappop(heap)
        d, w = dirs[group], weights[group]
        axis = np.argmax(np.ptp(d, axis=0))
        sort = np.argsort(d[:, axis], kind="stable")
        cumulative = np.cumsum(w[sort])
        cut = int(np.searchsorted(cumulative, 0.5 * cumulative[-1]))
        cut = min(max(cut, 1), len(group) - 1)
        for half in (group[sort[:cut]], group[sort[cut:]]):
            heapq.heappush(heap, entry(half))
    return sorted((group for _, _, group in heap), key=lambda g: int(g.min()))


#: Normals per block in :meth:`DirectionalLight.cosine_factor` (bounds N x lobes memory).
NORMALS_PER_BLOCK = 8192


@dataclass(frozen=True, eq=False)  # arrays inside: compare fields explicitly
class DirectionalLight:
    """A bright region of a map seen from afar, held as its own texels.

    ``direction``: unit world vector, the flux-weighted mean of its texels' directions;
    ``radius``: angular radius (radians) of a disc of the region's solid angle (what the
    CLI reports); ``irradiance``: RGB ``int (L - fill) dw`` over the region (W m^-2 on a
    surface facing all of it).

    The region itself: ``texel_dirs`` (T, 3) unit world vectors, ``texel_weights`` (T,)
    their share of the luminance flux (summing to 1: the density shadow rays are drawn
    from) and ``texel_channels`` (T, 3) their share of each channel's flux (each column
    summing to 1; default: the luminance share -- a light of one colour). Without texels
    the light is a uniform disc of ``radius`` about ``direction`` (:meth:`disc`; radius 0:
    a point). Texels are grouped into ``lobes`` (3, K, 3): per channel ``c`` and group
    ``g`` (:func:`texel_groups`) the weighted *sum* ``l_cg = sum_{t in g} w^c_t d_t``, so
    ``max(0, n . l_cg) = sum_{t in g} w^c_t max(0, n . d_t)`` exactly whenever no texel of
    the group is below the horizon of ``n``. Unshadowed irradiance is the sum over the
    texels per channel: ``E_c(n) = irradiance_c sum_t w^c_t max(0, n . d_t)``
    (:meth:`irradiance_at`; never the centre direction alone).
    """

    direction: np.ndarray
    radius: float
    irradiance: np.ndarray
    texel_dirs: np.ndarray | None = None
    texel_weights: np.ndarray | None = None
    texel_channels: np.ndarray | None = None
    lobes: np.ndarray = field(init=False, repr=False)
    _order: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "direction", np.asarray(self.direction, dtype=np.float64))
        set_(self, "irradiance", np.asarray(self.irradiance, dtype=np.float64))
        set_(self, "radius", float(self.radius))
        if self.texel_dirs is None:
            count = 1 if self.radius <= 0 else DISC_TEXELS
            dirs = cone_directions(self.direction, max(self.radius, 0.0), count)
            weights = np.full(count, 1.0 / count)
        else:
            dirs = np.asarray(self.texel_dirs, dtype=np.float64)
            weights = np.asarray(self.texel_weights, dtype=np.float64)
            if dirs.ndim != 2 or dirs.shape[1] != 3 or weights.shape != (len(dirs),):
                raise ValueError(
                    f"texel_dirs must be (T, 3) and texel_weights (T,), got {dirs.shape} "
                    f"and {weights.shape}"
                )
            if len(dirs) == 0 or not weights.sum() > 0 or np.any(weights < 0):
                raise ValueError("a light needs texels with non-negative weights summing > 0")
            weights = weights / weights.sum()
        if self.texel_channels is None:
            channels = np.repeat(weights[:, None], 3, axis=1)
        else:
            channels = np.asarray(self.texel_channels, dtype=np.float64)
            if channels.shape != (len(dirs), 3) or np.any(channels < 0):
                raise ValueError(
                    f"texel_channels must be (T, 3) non-negative, got {channels.shape}"
                )
            total = channels.sum(axis=0)
            channels = np.where(total > 0, channels / np.maximum(total, 1e-300), weights[:, None])
        groups = texel_groups(dirs, weights)
        lobes = np.stack([np.array([channels[g, c] @ dirs[g] for g in groups]) for c in range(3)])
        set_(self, "texel_dirs", dirs)
        set_(self, "texel_weights", weights)
        set_(self, "texel_channels", channels)
        set_(self, "lobes", lobes)
        set_(self, "_order", np.concatenate(groups))

    @classmethod
    def from_texels(
        cls, dirs: np.ndarray, flux: np.ndarray, solid_angle: float
    ) -> DirectionalLight:
        """The light of texels ``dirs`` (T, 3) carrying RGB ``flux`` (T, 3) = ``(L - fill) Omega``.

        ``solid_angle`` (sr) of the texels gives :attr:`radius`.
        """
        dirs = np.asarray(dirs, dtype=np.float64)
        flux = np.maximum(np.asarray(flux, dtype=np.float64), 0.0)
        weights = flux @ REC709
        mean = weights @ dirs
        radius = float(np.arccos(np.clip(1.0 - solid_angle / (2.0 * np.pi), -1.0, 1.0)))
        return cls(mean / np.linalg.norm(mean), radius, flux.sum(axis=0), dirs, weights, flux)

    @classmethod
    def disc(cls, direction: np.ndarray, radius: float, irradiance: np.ndarray) -> DirectionalLight:
        """A uniform disc of angular ``radius`` about unit ``direction`` (0: a point)."""
        return cls(direction, radius, irradiance)

    @property
    def spread(self) -> float:
        """Angular radius (radians) of the uniform disc whose flux is as concentrated.

        From the mean resultant length ``m = |sum_t w_t d_t|`` (a uniform cap of radius
        ``r`` has ``m = (1 + cos r) / 2``): a sun in its glow spreads little although its
        region is wide.
        """
        m = float(np.linalg.norm(self.texel_weights @ self.texel_dirs))
        return float(np.arccos(np.clip(2.0 * m - 1.0, -1.0, 1.0)))

    def rotated(self, R: np.ndarray) -> DirectionalLight:
        """The light turned by the rotation ``R`` (world frame); its lobes turn along."""
        R = np.asarray(R, float)
        out = copy.copy(self)
        for name in ("direction", "texel_dirs", "lobes"):
            object.__setattr__(out, name, getattr(self, name) @ R.T)
        return out

    def cosine_factor(self, normals: np.ndarray) -> np.ndarray:
        """``sum_t w^c_t max(0, n . d_t)`` (N, 3) per channel for unit ``normals`` (N, 3).

        By lobes: exact wherever no lobe straddles the horizon of ``n`` (lobes are at
        most :data:`LOBE_RADIUS` wide); 1 for a surface facing every texel head-on.
        """
        normals = np.asarray(normals, dtype=np.float64)
        out = np.empty((len(normals), 3))
        for s in range(0, len(normals), NORMALS_PER_BLOCK):
            block = normals[s : s + NORMALS_PER_BLOCK]
            for c in range(3):
                out[s : s + NORMALS_PER_BLOCK, c] = np.maximum(block @ self.lobes[c].T, 0).sum(1)
        return out

    def irradiance_at(self, normals: np.ndarray) -> np.ndarray:
        """Unshadowed irradiance (N, 3) on surfaces with unit ``normals`` (N, 3)."""
        return self.cosine_factor(normals) * self.irradiance[None, :]

    def shadow_rays(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Shadow rays drawn from the light's own flux: directions (S, 3), channel weights (S, 3).

        Stratified: the texels, group by group, are cut into ``count`` runs of equal
        luminance flux and each ray takes the texel at the middle of its run, so every ray
        stands for ``1 / count`` of it. A channel's estimate weighs a ray by
        ``w^c_t / w_t`` (its texel's share of that channel over its share of the
        luminance): unbiased for every channel of a light whose colour varies.
        """
        if count < 1:
            raise ValueError(f"count must be >= 1, got {count}")
        cumulative = np.cumsum(self.texel_weights[self._order])
        picks = np.searchsorted(cumulative, (np.arange(count) + 0.5) / count * cumulative[-1])
        texels = self._order[np.minimum(picks, len(cumulative) - 1)]
        ratios = self.texel_channels[texels] / self.texel_weights[texels, None]
        return self.texel_dirs[texels], ratios


def shadow_ray_count(light: DirectionalLight, base: int = BASE_SHADOW_RAYS) -> int:
    """Shadow rays per vertex for ``light``, following its angular spread.

    ``base`` up to a :attr:`~DirectionalLight.spread` of :data:`NARROW_RADIUS`, then in
    proportion to the solid angle of that spread (a wider penumbra needs as many rays
    per unit of it), at most :data:`MAX_SHADOW_RAYS`. The display, the CPU picture and the
    plan all count rays with this function.
    """
    wide = max(light.spread, NARROW_RADIUS)
    grow = (1.0 - np.cos(wide)) / (1.0 - np.cos(NARROW_RADIUS))
    return int(min(MAX_SHADOW_RAYS, max(base, round(base * grow))))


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
    total_flux = float((luminance * omega).sum())
    bright = luminance > threshold
    labels, count = _sphere_components(bright)
    dirs = latlong.orientation @ latlong_directions(h, w).reshape(-1, 3).T
    dirs = dirs.T.reshape(h, w, 3)
    flux = np.bincount(labels[bright], weights=(luminance * omega)[bright], minlength=count)
    candidates = np.argsort(-flux)
    boxes = ndimage.find_objects(labels + 1)
    found: list[tuple[float, np.ndarray, np.ndarray]] = []
    for label in candidates:
        rows, cols = boxes[label]
        rows = slice(max(rows.start - RING_TEXELS, 0), min(rows.stop + RING_TEXELS, h))
        cols = slice(max(cols.start - RING_TEXELS, 0), min(cols.stop + RING_TEXELS, w))
        # everything of one component within its box and ring (row-major like the whole
        # map: the same texels in the same order, so the same sums)
        window, window_omega = image[rows, cols], omega[rows, cols]
        inside = labels[rows, cols] == label
        ring = ndimage.binary_dilation(inside, iterations=RING_TEXELS) & ~bright[rows, cols]
        fill = np.median(window[ring], axis=0) if ring.any() else np.zeros(3)
        excess_luminance = np.maximum(window - fill, 0.0) @ REC709
        for part_in_window in _core_and_glow(inside, excess_luminance, window_omega):
            excess = np.maximum(window[part_in_window] - fill, 0.0)
            part_flux = float((excess @ REC709) @ window_omega[part_in_window])
            if part_flux > MIN_FLUX_SHARE * total_flux:
                part = np.zeros_like(bright)
                part[rows, cols] = part_in_window
                found.append((part_flux, part, fill))
    found.sort(key=lambda item: -item[0])
    if len(found) > max_lights > 0:  # the last light holds every region left over
        rest = found[max_lights - 1 :]
        fills = np.zeros_like(image)
        for _, part, fill in rest:
            fills[part] = fill
        merged = np.logical_or.reduce([part for _, part, _ in rest])
        found = [*found[: max_lights - 1], (sum(f for f, _, _ in rest), merged, fills[merged])]
    residual = image.copy()
    lights = []
    for _, part, fill in found[:max_lights]:
        excess = np.maximum(image[part] - fill, 0.0) * omega[part][:, None]
        residual[part] = np.minimum(residual[part], fill)
        lights.append(DirectionalLight.from_texels(dirs[part], excess, float(omega[part].sum())))
    rest = Environment(
        "latlong",
        residual.astype(np.float32),
        latlong.orientation,
        f"{env.source} (residual of {len(lights)} lights)",
    )
    return LightSplit(tuple(lights), rest, float(threshold))


def _core_and_glow(inside: np.ndarray, excess: np.ndarray, omega: np.ndarray) -> list[np.ndarray]:
    """A component as one region, or as its core and its glow when its flux is concentrated.

    The core is the texels whose excess luminance is at least :data:`CORE_LEVEL` of the
    component's peak; it is split off when it holds at least :data:`CORE_FLUX` of the
    component's flux in at most :data:`CORE_AREA` of its solid angle (a sun's disc in its
    aureole), and the glow is the rest. A plateau (a bright sky, a window) stays whole.
    """
    peak = float(excess[inside].max())
    core = inside & (excess >= CORE_LEVEL * peak)
    glow = inside & ~core
    flux = excess * omega
    if (
        glow.any()
        and flux[core].sum() >= CORE_FLUX * flux[inside].sum()
        and omega[core].sum() <= CORE_AREA * omega[inside].sum()
    ):
        return [core, glow]
    return [inside]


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
