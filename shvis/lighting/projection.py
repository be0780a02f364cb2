"""Projection of environment maps onto SH, in the image's own frame (+Y up).

``"quadrature"`` is the default: every texel weighted by its exact solid angle.

* Lat-long maps are projected **separably**. In the native parametrisation
  ``e = (sin t cos p, sin t sin p, cos t)`` with ``p = -2 pi u`` the image is a function of
  (t, p) with the basis' polar axis along the map's; one (rows x W) . (W x 2(lmax+1))
  product with a cached cos/sin table gives ``sum_j L_ij cos(m p_j)`` and
  ``sum_j L_ij sin(m p_j)`` for the orders ``m <= lmax`` the basis needs (a full FFT
  computes all W/2 of them), and a sum over rows with the normalised Legendre values and
  the row solid angles finishes the job. The
  image frame is ``d = Q e`` with the proper rotation ``Q`` = :data:`NATIVE_TO_IMAGE`, so
  the image-frame coefficients are ``rotate(c_native, Q)``.
* Cube maps use all texels with precomputed basis values and exact texel solid angles,
  cached per (face size, lmax) (thesis 3.2.2).
* ``"dense"`` is the texel x coefficient product on a lat-long map, the slow reference.

Row weights: ``"solid_angle"`` (default) treats texels as constant over their area, the
physical meaning of an HDR pixel; for a smooth function point-sampled at texel centres
its error falls as h^2 (about 1e-6 relative at 2048 x 1024). ``"fejer"`` uses Fejer's
first rule in cos(theta) (the texel-centre rows are its Chebyshev nodes), exact for
band-limited point samples with lmax < H.
"""

from __future__ import annotations

import functools

import numpy as np

from shvis.lighting.frames import (
    cube_directions,
    cube_texel_solid_angles,
    latlong_directions,
    latlong_row_solid_angles,
)
from shvis.sh import eval_basis, n_coeffs, rotate
from shvis.sh.conventions import band_and_order, check_lmax, index

#: ``d = Q e``: native lat-long parametrisation (polar axis +Z, p = -2 pi u) to image frame.
NATIVE_TO_IMAGE = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])

#: Texels per chunk in the dense products (bounds the (chunk, n) basis block).
DENSE_CHUNK = 1 << 16


ROW_RULES = ("solid_angle", "fejer")
#: Arithmetic of the row product. ``"float32"`` (default) reads the float32 pixels as they
#: are and accumulates in float32: off the dense float64 result by 1e-8 (noise, 2048 x 1024)
#: to 2e-7 (a sun map) of the largest coefficient at lmax 8 -- tested at 1e-6, far below a
#: half-float EXR's own 1e-3 quantisation. ``"float64"`` equals the dense product to 1e-12.
PRECISIONS = ("float32", "float64")


@functools.lru_cache(maxsize=8)
def _row_orders(width: int, lmax: int, precision: str, channels: int) -> np.ndarray:
    """The row transform's table for interleaved channels: (W C, 2 (lmax+1) C), cached.

    Columns ``cos(m p_j)`` then ``-sin(m p_j)`` for m = 0 .. lmax at the texel centres
    ``p_j = 2 pi (j + 1/2) / W``, each as a C x C identity block (``kron``), so a row of
    the image as it lies in memory, ``(W C,)``, is transformed in one product with no
    transposed copy of the image; the zero blocks cost less than that copy. Read-only.
    """
    angle = 2.0 * np.pi * np.outer(np.arange(width) + 0.5, np.arange(lmax + 1)) / width
    table = np.concatenate([np.cos(angle), -np.sin(angle)], axis=1)
    table = np.kron(table, np.eye(channels)).astype(precision)
    table.setflags(write=False)
    return table


@functools.lru_cache(maxsize=8)
def _row_legendre(height: int, width: int, lmax: int, rule: str) -> np.ndarray:
    """Each row's weighted Legendre factors at the positive orders: (H, n), cached.

    ``sqrt(2) Pbar_lm`` (m > 0) or ``Pbar_l0`` at the row's colatitude, times the row's
    per-texel weight (:func:`latlong_row_weights`). Read-only.
    """
    theta = (np.arange(height) + 0.5) * np.pi / height
    rows = np.stack([np.sin(theta), np.zeros(height), np.cos(theta)], axis=1)  # native, p = 0
    legendre = eval_basis(rows, lmax)
    legendre *= latlong_row_weights(height, width, rule)[:, None]
    band, order = band_and_order(n_coeffs(lmax))
    positive = np.array([index(l, abs(mm)) for l, mm in zip(band, order, strict=True)])
    table = np.ascontiguousarray(legendre[:, positive])
    table.setflags(write=False)
    return table


def latlong_row_weights(height: int, width: int, rule: str = "solid_angle") -> np.ndarray:
    """Per-texel weight of each row, (H,): exact solid angles or Fejer's first rule."""
    if rule == "solid_angle":
        return latlong_row_solid_angles(height, width)
    if rule == "fejer":
        theta = (np.arange(height) + 0.5) * np.pi / height
        j = np.arange(1, height // 2 + 1)
        series = (np.cos(2 * np.outer(theta, j)) / (4 * j**2 - 1)).sum(axis=1)
        return (2.0 / height) * (1.0 - 2.0 * series) * (2.0 * np.pi / width)
    raise ValueError(f"unknown row rule {rule!r}; choose one of {', '.join(ROW_RULES)}")


def project_latlong(
    image: np.ndarray, lmax: int, rule: str = "solid_angle", precision: str = "float32"
) -> np.ndarray:
    """Separable projection of an (H, W, C) lat-long map (see module docstring): (n, C).

    ``precision``: see :data:`PRECISIONS`; the Legendre sum is float64 either way.
    """
    lmax = check_lmax(lmax)
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    h, w, c = image.shape
    if lmax >= w // 2:
        raise ValueError(f"lmax {lmax} needs a map wider than {2 * lmax} texels, got {w}")
    table = _row_orders(w, lmax, precision, c)
    data = image if image.dtype == table.dtype else image.astype(table.dtype)
    rows = (np.ascontiguousarray(data).reshape(h, w * c) @ table).astype(np.float64)
    rows = rows.reshape(h, 2 * (lmax + 1), c)  # (H, 2M, C): cos orders, then sin orders
    spectrum = rows[:, : lmax + 1] + 1j * rows[:, lmax + 1 :]  # (H, M, C), a shifted rfft
    _, order = band_and_order(n_coeffs(lmax))
    trig = np.where(
        (order >= 0)[None, :, None],
        spectrum.real[:, np.abs(order)],
        spectrum.imag[:, np.abs(order)],
    )  # (H, n, C)
    native = np.einsum("hn,hnc->nc", _row_legendre(h, w, lmax, rule), trig)
    return rotate(native, NATIVE_TO_IMAGE)


def project_latlong_dense(image: np.ndarray, lmax: int) -> np.ndarray:
    """The reference: ``sum_t L_t Y(d_t) Omega_t`` over every texel, chunked: (n, C)."""
    lmax = check_lmax(lmax)
    h, w, c = image.shape
    dirs = latlong_directions(h, w).reshape(-1, 3)
    weights = np.repeat(latlong_row_solid_angles(h, w), w)
    values = image.reshape(-1, c).astype(np.float64) * weights[:, None]
    out = np.zeros((n_coeffs(lmax), c))
    for s in range(0, len(dirs), DENSE_CHUNK):
        out += eval_basis(dirs[s : s + DENSE_CHUNK], lmax).T @ values[s : s + DENSE_CHUNK]
    return out


@functools.lru_cache(maxsize=2)
def cube_weighted_basis(size: int, lmax: int) -> np.ndarray:
    """``Y(d_t) Omega_t`` for every texel of an S-face cube: (6 S^2, n), read-only, cached."""
    dirs = cube_directions(size).reshape(-1, 3)
    omega = np.tile(cube_texel_solid_angles(size).reshape(-1), 6)
    basis = eval_basis(dirs, lmax) * omega[:, None]
    basis.setflags(write=False)
    return basis


def project_cube(faces: np.ndarray, lmax: int) -> np.ndarray:
    """Exact-solid-angle projection of (6, S, S, C) cube faces: (n, C)."""
    lmax = check_lmax(lmax)
    size, c = faces.shape[1], faces.shape[3]
    return cube_weighted_basis(size, lmax).T @ faces.reshape(-1, c).astype(np.float64)
