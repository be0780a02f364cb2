"""How ``vtkSphericalHarmonics`` sees a lat-long map, in shvis terms (pure numpy).

VTK maps pixel (i, j) of an H x W image to ``n = (sin t cos p, -cos t, sin t sin p)`` with
``t = (i + 1/2) pi / H`` and ``p = (2 (j + 1/2) / W - 1) pi`` (its rows counted as stored,
i.e. bottom-up for a VTK image), and projects onto nine basis functions equal to ours. So
for the same rows VTK's direction is ``n = A d`` of ours with the *improper* matrix
:data:`VTK_FROM_SHVIS` (a mirror), and VTK's table holds ``(-1)^l rotate(c, -A)``:
``Y(A d) = Y(-(-A) d) = (-1)^l Y((-A) d)``, where ``-A`` is a proper rotation.
"""

from __future__ import annotations

import numpy as np

from shvis.sh import rotate, to_convention
from shvis.sh.conventions import band_and_order, check_coeffs

#: ``n_vtk = A d_shvis`` for the same pixel (rows in the same order).
VTK_FROM_SHVIS = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])


def vtk_table_from_shvis(light: np.ndarray) -> np.ndarray:
    """The (3, 9) table ``vtkSphericalHarmonics`` computes for a map with coefficients ``light``.

    ``light`` (n >= 9, 3) are shvis coefficients of the same image, same row order.
    """
    c = check_coeffs(light)[:9]
    band, _ = band_and_order(9)
    turned = rotate(c, -VTK_FROM_SHVIS) * ((-1.0) ** band)[:, None]
    return to_convention(turned, "vtk")
