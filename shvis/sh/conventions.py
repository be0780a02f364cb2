"""The SH conventions of shvis, in one place, and the checks every entry point uses.

Basis
    Real orthonormal spherical harmonics on Cartesian unit vectors (thesis eq. 1.13,
    ``docs/conventions.md``)::

        Y_lm = sqrt(2) K_lm cos(m phi)   P_l^m(cos theta)    m > 0
        Y_lm = sqrt(2) K_lm sin(|m| phi) P_l^|m|(cos theta)  m < 0
        Y_l0 = K_l0 P_l^0(cos theta)

    with the Condon-Shortley phase ``(-1)^m`` inside ``P_l^m`` (thesis eq. 1.17).
    The polar axis is +Z: ``Y_1,0 = +0.4886 z``, ``Y_1,-1 = -0.4886 y``,
    ``Y_1,1 = -0.4886 x`` -- the layout of D3DX/DirectXSH and google/spherical-harmonics.

Index
    Coefficient ``(l, m)`` lives at flat index ``i = l (l + 1) + m``; a basis up to band
    ``lmax`` has ``n = (lmax + 1)^2`` coefficients. :func:`index` owns this rule.

Rotation
    ``rotate(c, R)`` returns the coefficients of ``g(w) = f(R^T w)``: the function turned
    by ``R`` (a proper rotation, det +1), applied band by band.
"""

from __future__ import annotations

import numpy as np

#: Largest band any routine accepts; the recurrences stay accurate far beyond it.
MAX_LMAX = 2000

#: Tolerance on ``R^T R = I`` and ``det R = 1`` for rotation matrices.
ROTATION_TOL = 1e-6


def n_coeffs(lmax: int) -> int:
    """Number of coefficients ``(lmax + 1)^2`` of a basis up to band ``lmax``."""
    check_lmax(lmax)
    return (lmax + 1) ** 2


def index(l: int, m: int) -> int:
    """Flat coefficient index ``l (l + 1) + m`` of band ``l``, order ``m`` (``|m| <= l``)."""
    if l < 0 or abs(m) > l:
        raise ValueError(f"(l, m) must satisfy l >= 0 and |m| <= l, got ({l}, {m})")
    return l * (l + 1) + m


def band_and_order(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Band ``l`` and order ``m`` of every flat index ``0 .. n-1``; ``n`` must be a square."""
    lmax_of(n)  # validates that n is a square
    i = np.arange(n)
    band = np.floor(np.sqrt(i)).astype(int)
    band[(band + 1) ** 2 <= i] += 1  # guard sqrt rounding for huge i
    return band, i - band * (band + 1)


def lmax_of(n: int) -> int:
    """Band limit of a coefficient vector of length ``n``; ``n`` must be a perfect square."""
    root = int(round(np.sqrt(n)))
    if n < 1 or root * root != n:
        raise ValueError(
            f"a coefficient array needs (lmax + 1)^2 entries (1, 4, 9, 16, ...), got {n}"
        )
    return root - 1


def check_lmax(lmax: int, name: str = "lmax") -> int:
    """Return ``lmax`` as int, or raise ``ValueError`` if it is not in ``[0, MAX_LMAX]``."""
    if isinstance(lmax, bool) or not isinstance(lmax, (int, np.integer)):
        raise ValueError(f"{name} must be an integer in [0, {MAX_LMAX}], got {lmax!r}")
    if not 0 <= lmax <= MAX_LMAX:
        raise ValueError(f"{name} must be in [0, {MAX_LMAX}], got {lmax}")
    return int(lmax)


def check_dirs(dirs: np.ndarray, name: str = "dirs") -> np.ndarray:
    """Validate (N, 3) directions and return them normalised to unit length (float64).

    Raises ``ValueError`` naming the first zero, NaN or infinite row.
    """
    arr = np.asarray(dirs, dtype=np.float64)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {np.shape(dirs)}")
    x, y, z = arr[:, 0], arr[:, 1], arr[:, 2]
    sq = x * x + y * y + z * z  # column-wise: 2x faster than einsum on (N, 3) here
    if len(sq) and np.abs(sq - 1.0).max() < 2e-12:  # unit already (NaN fails this test too)
        return arr
    norm = np.sqrt(sq)
    bad = ~np.isfinite(norm) | (norm == 0.0)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name} must be finite and non-zero; {int(bad.sum())} bad row(s), "
            f"first at row {row}: {arr[row].tolist()}"
        )
    return arr / norm[:, None]


def check_coeffs(coeffs: np.ndarray, name: str = "coeffs") -> np.ndarray:
    """Validate a coefficient array of shape (n,) or (n, C) with ``n`` a square; float64."""
    arr = np.asarray(coeffs, dtype=np.float64)
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must have shape (n,) or (n, C), got {arr.shape}")
    lmax_of(arr.shape[0])
    return arr


def check_rotation(R: np.ndarray, name: str = "R") -> np.ndarray:
    """Validate a proper 3x3 rotation (orthonormal to ``ROTATION_TOL``, det +1)."""
    arr = np.asarray(R, dtype=np.float64)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or Inf: {arr.tolist()}")
    ortho = np.abs(arr.T @ arr - np.eye(3)).max()
    if ortho > ROTATION_TOL:
        raise ValueError(f"{name} is not orthonormal: max |R^T R - I| = {ortho:.3g}")
    det = np.linalg.det(arr)
    if abs(det - 1.0) > ROTATION_TOL:
        raise ValueError(f"{name} must be a proper rotation with det +1, got det = {det:.6g}")
    return arr
