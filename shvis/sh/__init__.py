"""``shvis.sh``: the numpy core of SH lighting.

Real SH basis, sampling, projection, rotation, zonal harmonics and windowing. Headless:
nothing here imports VTK or Qt.

Conventions: :mod:`shvis.sh.conventions` (and ``docs/conventions.md``).
"""

from shvis.sh.adapters import from_convention, to_convention
from shvis.sh.basis import eval_basis
from shvis.sh.conventions import MAX_LMAX, band_and_order, index, lmax_of, n_coeffs
from shvis.sh.projection import project, project_function, reconstruct
from shvis.sh.rotation import rotate, rotation_blocks, rotation_matrix
from shvis.sh.sampling import gauss_legendre, sample_cosine_hemisphere, sample_sphere
from shvis.sh.windowing import apply_window, dering, window
from shvis.sh.zonal import clamped_cosine_zh, convolve_zonal, rotate_zonal

__all__ = [
    "MAX_LMAX",
    "apply_window",
    "band_and_order",
    "clamped_cosine_zh",
    "convolve_zonal",
    "dering",
    "eval_basis",
    "from_convention",
    "gauss_legendre",
    "index",
    "lmax_of",
    "n_coeffs",
    "project",
    "project_function",
    "reconstruct",
    "rotate",
    "rotate_zonal",
    "rotation_blocks",
    "rotation_matrix",
    "sample_cosine_hemisphere",
    "sample_sphere",
    "to_convention",
    "window",
]
