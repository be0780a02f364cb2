"""Converting coefficient vectors between shvis and other SH conventions.

* ``"shvis"`` (= ``"directxsh"`` = ``"google"``): the convention of
  :mod:`shvis.sh.conventions`, Condon-Shortley phase included.
* ``"sphericart"`` (= ``"three.js"``): the same real basis and index layout without the
  Condon-Shortley phase, i.e. ``Y_lm^theirs = (-1)^|m| Y_lm^ours``; coefficients convert
  with the same signs (three.js stores only lmax = 2).
* ``"vtk"``: the layout of ``vtkSphericalHarmonics`` / ``vtkOpenGLRenderer``: order 2 only,
  a (C, 9) table (one row per colour channel). Its nine basis functions are ours, signs
  included (``-0.488603 n_y``, ``0.488603 n_z``, ``-0.488603 n_x``, ...), so the adapter
  is a transpose and a truncation to lmax = 2. The *frame* in which VTK evaluates them is
  a separate matter: see :func:`shvis.lighting.vtk_sh.vtk_latlong_frame`.
"""

from __future__ import annotations

import numpy as np

from shvis.sh.conventions import band_and_order, check_coeffs

CONVENTIONS = ("shvis", "directxsh", "google", "sphericart", "three.js", "vtk")

#: vtkSphericalHarmonics' nine coefficients: bands 0..2.
VTK_N_COEFFS = 9


def _signs(convention: str, n: int) -> np.ndarray:
    if convention in ("shvis", "directxsh", "google", "vtk"):
        return np.ones(n)
    if convention in ("sphericart", "three.js"):
        _, m = band_and_order(n)
        return (-1.0) ** np.abs(m)
    raise ValueError(f"unknown convention {convention!r}; choose one of {', '.join(CONVENTIONS)}")


def to_convention(coeffs: np.ndarray, convention: str) -> np.ndarray:
    """Shvis coefficients (n,) or (n, C) expressed in another convention.

    For ``"vtk"`` the result is the (C, 9) table (a (9,) vector for (n,) input), bands
    above 2 dropped; other conventions keep the input's shape.
    """
    c = check_coeffs(coeffs)
    s = _signs(convention, c.shape[0])
    out = c * (s if c.ndim == 1 else s[:, None])
    if convention == "vtk":
        if c.shape[0] < VTK_N_COEFFS:
            raise ValueError(f"VTK's layout needs lmax >= 2 (9 coefficients), got {c.shape[0]}")
        return out[:VTK_N_COEFFS].T.copy()
    return out


def from_convention(coeffs: np.ndarray, convention: str) -> np.ndarray:
    """Another convention's coefficients expressed in the shvis basis: (n,) or (n, C).

    For ``"vtk"`` the input is the (C, 9) table (or a (9,) vector).
    """
    if convention == "vtk":
        table = np.asarray(coeffs, dtype=np.float64)
        if table.shape[-1] != VTK_N_COEFFS or table.ndim not in (1, 2):
            raise ValueError(f"a VTK SH table has shape (C, 9) or (9,), got {table.shape}")
        return table.T.copy()
    return to_convention(coeffs, convention)  # the sign maps are involutions
