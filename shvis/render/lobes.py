"""SH lobes as radial surfaces: radius ``|f(w)|``, coloured by the sign of ``f`` (thesis fig. 2).

Positive lobes are green and negative lobes red, as in the thesis. Meshes are built on a
latitude-longitude grid of the unit sphere with the shvis basis (polar axis +Z).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.sh import eval_basis, index, lmax_of, n_coeffs
from shvis.sh.conventions import check_lmax

POSITIVE = (0.15, 0.75, 0.2)
NEGATIVE = (0.85, 0.15, 0.1)


def lobe_mesh(coeffs: np.ndarray, resolution: int = 64) -> pv.PolyData:
    """Radial surface of ``f = sum c_i Y_i``: points at ``|f(w)| w``, point data ``"sign"``.

    Parameters
    ----------
    coeffs : (n,) array_like
        SH coefficients of one channel.
    resolution : int, default 64
        Grid size in theta; phi gets twice as many.
    """
    c = np.asarray(coeffs, dtype=np.float64)
    lmax = lmax_of(c.shape[0])
    sphere = pv.Sphere(radius=1.0, theta_resolution=2 * resolution, phi_resolution=resolution)
    dirs = np.asarray(sphere.points, dtype=np.float64)
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    values = eval_basis(dirs, lmax) @ c
    lobe = sphere.copy()
    lobe.points = dirs * np.abs(values)[:, None]
    lobe.point_data["sign"] = np.sign(values)
    lobe.point_data["value"] = values
    return lobe


def basis_lobe(l: int, m: int, resolution: int = 64) -> pv.PolyData:
    """Lobe of the single basis function ``Y_lm``."""
    c = np.zeros(n_coeffs(l))
    c[index(l, m)] = 1.0
    return lobe_mesh(c, resolution)


def add_lobe(plotter: pv.Plotter, lobe: pv.PolyData, offset=(0.0, 0.0, 0.0)):
    """Draw a lobe with the sign colours, translated by ``offset``; returns the actor."""
    colors = np.where(lobe.point_data["sign"][:, None] >= 0, POSITIVE, NEGATIVE)
    moved = lobe.translate(offset, inplace=False)
    moved.point_data["rgb"] = (colors * 255).astype(np.uint8)
    return plotter.add_mesh(
        moved, scalars="rgb", rgb=True, smooth_shading=True, show_scalar_bar=False
    )


#: Bands a basis picture holds: (lmax+1)^2 lobes, 121 at lmax 10 (each a 48-step mesh,
#: about a second of work per band at the top).
MAX_PICTURE_LMAX = 10


def basis_pyramid(plotter: pv.Plotter, lmax: int = 4, spacing: float = 1.1) -> None:
    """Every ``Y_lm`` up to ``lmax``: band ``l`` in row ``l`` (top: 0), order ``m`` in column m."""
    check_lmax(lmax)
    if lmax > MAX_PICTURE_LMAX:
        raise ValueError(
            f"lmax {lmax} would draw {(lmax + 1) ** 2} lobes; a basis picture holds at most "
            f"lmax {MAX_PICTURE_LMAX} ({(MAX_PICTURE_LMAX + 1) ** 2} lobes)"
        )
    for l in range(lmax + 1):
        for m in range(-l, l + 1):
            lobe = basis_lobe(l, m, resolution=48)
            scale = 1.0 / max(np.abs(lobe.points).max(), 1e-12) * 0.5
            lobe.points *= scale
            add_lobe(plotter, lobe, offset=(m * spacing, 0.0, -l * spacing))
    # rows in the x-z plane, +Z (the polar axis) up on screen, seen slightly from above
    centre = np.array([0.0, 0.0, -lmax * spacing / 2])
    dist = 2.4 * (lmax + 1) * spacing
    plotter.camera_position = [
        tuple(centre + dist * np.array([0.25, -1.0, 0.35])),
        tuple(centre),
        (0.0, 0.0, 1.0),
    ]
    plotter.enable_parallel_projection()
    plotter.reset_camera()  # keeps the view direction, fits every lobe


def save_basis_picture(path: Path, lmax: int = 4, size: tuple[int, int] = (1200, 1000)) -> Path:
    """Render the basis pyramid offscreen to a PNG at ``path``; returns the path."""
    from shvis.io_utils import atomic_path
    from shvis.render.offscreen import offscreen_plotter

    if lmax > MAX_PICTURE_LMAX:
        basis_pyramid(None, lmax)  # refuses before a plotter is made
    plotter = offscreen_plotter(size)
    try:
        plotter.set_background("white")
        basis_pyramid(plotter, lmax)
        plotter.add_text(
            f"real SH basis, l = 0..{lmax} (green +, red -), polar axis +Z",
            font_size=12,
            color="black",
        )
        path = Path(path)
        with atomic_path(path) as tmp:
            plotter.screenshot(str(tmp))
    finally:
        plotter.close()
    return path
