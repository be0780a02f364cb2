"""Sample directions and quadrature weights on the sphere and the hemisphere.

Every scheme returns ``(dirs, weights)``: ``dirs`` (N, 3) float64 unit vectors and
``weights`` (N,) float64 such that ``sum(weights * f(dirs))`` estimates an integral:

* sphere schemes (``sample_sphere``) estimate ``int_S2 f(w) dw``; weights sum to 4 pi;
* cosine-weighted hemisphere schemes (``sample_cosine_hemisphere``) are distributed with
  density ``cos(theta) / pi`` about +Z and estimate ``int_H f(w) cos(theta) dw``; their
  weights are ``pi / N`` and sum to pi (the projected solid angle of the hemisphere).

The unit-square point sets are mapped with ``z = 1 - 2u``, ``phi = 2 pi v`` on the sphere
(area preserving) and with Malley's method ``z = sqrt(1 - u)``, ``phi = 2 pi v`` on the
hemisphere. ``"gauss_legendre"`` is the product Gauss-Legendre (in cos theta) x uniform
(in phi) rule, exact for the product of two functions band-limited to ``lmax``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from shvis.sh.conventions import check_lmax

SphereScheme = Literal["uniform", "stratified", "fibonacci", "hammersley", "gauss_legendre"]
HemisphereScheme = Literal["uniform", "stratified", "fibonacci", "hammersley"]

SPHERE_SCHEMES: tuple[str, ...] = (
    "uniform",
    "stratified",
    "fibonacci",
    "hammersley",
    "gauss_legendre",
)
HEMISPHERE_SCHEMES: tuple[str, ...] = ("uniform", "stratified", "fibonacci", "hammersley")

GOLDEN_RATIO = (1.0 + np.sqrt(5.0)) / 2.0


def unit_square(scheme: str, n: int, seed: int | None = None) -> np.ndarray:
    """Points ``(u, v)`` in [0, 1)^2 for a scheme: (n, 2) float64.

    ``"uniform"``: i.i.d. uniform. ``"stratified"``: one jittered point in each of ``n``
    equal-area cells -- ``k = round(sqrt(n))`` rows in ``u``, row ``r`` holding ``c_r``
    (``n // k`` or one more) columns and ``c_r / n`` of the height, so exactly ``n`` points
    and every cell ``1 / n`` of the square (a ``k x k`` grid, the thesis' method, when
    ``n = k^2``). ``"fibonacci"``: ``((i + 1/2) / n, frac(i / golden ratio))``, shifted by a
    random toroidal offset when ``seed`` is given. ``"hammersley"``: ``(i / n,
    radical_inverse_2(i))`` with the same optional offset.
    """
    n = _check_count(n)
    rng = np.random.default_rng(seed)
    if scheme == "uniform":
        return rng.random((n, 2))
    if scheme == "stratified":
        return _stratified(n, rng)
    i = np.arange(n, dtype=np.float64)
    if scheme == "fibonacci":
        pts = np.stack([(i + 0.5) / n, np.mod(i / GOLDEN_RATIO, 1.0)], axis=1)
    elif scheme == "hammersley":
        pts = np.stack([i / n, radical_inverse_base2(np.arange(n))], axis=1)
    else:
        raise ValueError(
            f"unknown sampling scheme {scheme!r}; choose one of {', '.join(SPHERE_SCHEMES)}"
        )
    if seed is not None:
        pts = np.mod(pts + rng.random(2), 1.0)  # Cranley-Patterson rotation
    return pts


def _stratified(n: int, rng: np.random.Generator) -> np.ndarray:
    """One jittered point per equal-area cell; rows of ``n // k`` or ``n // k + 1`` cells."""
    k = max(1, int(round(np.sqrt(n))))
    counts = np.full(k, n // k) + (np.arange(k) < n % k)
    row = np.repeat(np.arange(k), counts)  # row of each point
    col = np.arange(n) - np.repeat(np.cumsum(counts) - counts, counts)
    top = np.repeat((np.cumsum(counts) - counts) / n, counts)  # u where the row starts
    jitter = rng.random((n, 2))
    u = top + jitter[:, 0] * counts[row] / n
    v = (col + jitter[:, 1]) / counts[row]
    return np.stack([u, v], axis=1)


def radical_inverse_base2(i: np.ndarray) -> np.ndarray:
    """Van der Corput radical inverse in base 2 of non-negative integers (< 2^32)."""
    bits = np.asarray(i, dtype=np.uint64)
    out = np.zeros(bits.shape, dtype=np.float64)
    scale = 0.5
    for _ in range(32):
        out += (bits & np.uint64(1)).astype(np.float64) * scale
        bits >>= np.uint64(1)
        scale *= 0.5
    return out


def sample_sphere(
    scheme: SphereScheme, n: int, seed: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Directions on the unit sphere with weights summing to 4 pi.

    ``n`` is the count returned, except for ``"gauss_legendre"``: the product rule of the
    smallest band limit with at least ``n`` points (``(lmax + 1) x (2 lmax + 2)``).
    """
    if scheme == "gauss_legendre":
        n = _check_count(n)
        lmax = max(0, int(np.ceil(np.sqrt(n / 2.0))) - 1)
        return gauss_legendre(lmax, seed=seed)
    uv = unit_square(scheme, n, seed)
    z = 1.0 - 2.0 * uv[:, 0]
    dirs = _from_z_phi(z, 2.0 * np.pi * uv[:, 1])
    return dirs, np.full(len(dirs), 4.0 * np.pi / len(dirs))


def sample_cosine_hemisphere(
    scheme: HemisphereScheme, n: int, seed: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Cosine-distributed directions about +Z; weights ``pi / N`` estimate ``int f cos``."""
    if scheme not in HEMISPHERE_SCHEMES:
        raise ValueError(
            f"unknown hemisphere scheme {scheme!r}; choose one of {', '.join(HEMISPHERE_SCHEMES)}"
        )
    uv = unit_square(scheme, n, seed)
    z = np.sqrt(np.clip(1.0 - uv[:, 0], 0.0, 1.0))
    dirs = _from_z_phi(z, 2.0 * np.pi * uv[:, 1])
    return dirs, np.full(len(dirs), np.pi / len(dirs))


def gauss_legendre(lmax: int, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Product Gauss-Legendre x uniform-phi rule exact for products of band-``lmax`` functions.

    ``lmax + 1`` Gauss-Legendre nodes in ``z = cos(theta)`` integrate polynomials of degree
    ``2 lmax + 1`` exactly, and ``2 lmax + 2`` equally spaced ``phi`` integrate
    trigonometric polynomials of degree ``2 lmax + 1``; so ``sum w Y_i Y_j = delta_ij`` for
    all ``i, j < (lmax + 1)^2``. With ``seed``, the whole grid is turned by a random
    rotation (still exact: rotations keep band limits). Weights sum to 4 pi.
    """
    lmax = check_lmax(lmax)
    z, wz = np.polynomial.legendre.leggauss(lmax + 1)
    n_phi = 2 * lmax + 2
    phi = 2.0 * np.pi * (np.arange(n_phi) + 0.5) / n_phi
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    dirs = _from_z_phi(zz.ravel(), pp.ravel())
    weights = np.repeat(wz * (2.0 * np.pi / n_phi), n_phi)
    if seed is not None:
        dirs = dirs @ random_rotation(seed).T
    return dirs, weights


def random_rotation(seed: int | None = None) -> np.ndarray:
    """A uniformly distributed proper rotation (3, 3) (scipy's Haar-measure sampler)."""
    from scipy.spatial.transform import Rotation

    return Rotation.random(random_state=seed).as_matrix()


def _from_z_phi(z: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Unit vectors from ``z = cos(theta)`` and azimuth ``phi`` about +Z."""
    r = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _check_count(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"sample count must be a positive integer, got {n!r}")
    return int(n)
