"""Bilinear radiance lookup in lat-long and cube maps, seamless across every edge.

Both lookups pad the image by one texel taken from across the edge -- the phi seam wraps,
each pole gets the mean of its ring of texels, and a cube face's border comes from its
neighbours -- so plain bilinear interpolation on the padded image is continuous everywhere
and single-valued at the poles. Directions are unit vectors in the image's own frame.
"""

from __future__ import annotations

import numpy as np

from shvis.lighting.frames import FACE_AXES, cube_face_coords, latlong_pixel_coords


def pad_latlong(image: np.ndarray) -> np.ndarray:
    """Pad an (H, W, C) map to (H + 2, W + 2, C) float64 for seamless lookups.

    The seam columns wrap; the rows above and below hold each pole ring's mean, the single
    value at the pole (see :func:`latlong_lookup`).
    """
    h, w = image.shape[:2]
    padded = np.empty((h + 2, w + 2, image.shape[2]), dtype=np.float64)
    padded[1:-1, 1:-1] = image
    padded[0, 1:-1] = image[0].mean(axis=0)  # the +Y pole
    padded[-1, 1:-1] = image[-1].mean(axis=0)  # the -Y pole
    padded[:, 0] = padded[:, -2]
    padded[:, -1] = padded[:, 1]
    return padded


def bilinear(padded: np.ndarray, row: np.ndarray, col: np.ndarray) -> np.ndarray:
    """Bilinear lookup at padded-image coordinates (texel centres at integers)."""
    h, w = padded.shape[:2]
    r0 = np.clip(np.floor(row).astype(np.intp), 0, h - 2)
    c0 = np.clip(np.floor(col).astype(np.intp), 0, w - 2)
    fr = np.clip(row - r0, 0.0, 1.0)[:, None]
    fc = np.clip(col - c0, 0.0, 1.0)[:, None]
    top = padded[r0, c0] * (1 - fc) + padded[r0, c0 + 1] * fc
    bottom = padded[r0 + 1, c0] * (1 - fc) + padded[r0 + 1, c0 + 1] * fc
    return top * (1 - fr) + bottom * fr


def latlong_lookup(padded: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Radiance at unit directions from a padded lat-long map: (N, C)."""
    h, w = padded.shape[0] - 2, padded.shape[1] - 2
    row, col = latlong_pixel_coords(dirs, h, w)
    # rows run from -0.5 (pole) to H - 0.5; within half a texel of a pole, blend the pole
    # row's texel with the ring mean, which sits exactly at the pole: p = 1 + 2 row there.
    p = row + 1.0
    p = np.where(row < 0, 1.0 + 2.0 * row, p)
    p = np.where(row > h - 1, h + 2.0 * (row - (h - 1)), p)
    return bilinear(padded, p, np.mod(col + 0.5, w) - 0.5 + 1.0)


def pad_cube(faces: np.ndarray) -> np.ndarray:
    """(6, S + 2, S + 2, C): each face with a one-texel border from its neighbours."""
    n_faces, size = faces.shape[:2]
    padded = np.zeros((n_faces, size + 2, size + 2, faces.shape[3]), dtype=faces.dtype)
    padded[:, 1:-1, 1:-1] = faces
    c = 2.0 * (np.arange(-1, size + 1) + 0.5) / size - 1.0  # centres incl. the border
    a, b = np.meshgrid(c, -c)
    border = np.ones_like(a, dtype=bool)
    border[1:-1, 1:-1] = False
    for f in range(6):
        fwd, up, right = FACE_AXES[f]
        d = fwd + a[border][:, None] * right + b[border][:, None] * up
        d /= np.linalg.norm(d, axis=1)[:, None]
        padded[f][border] = cube_nearest(faces, d)
    return padded


def cube_nearest(faces: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Nearest-texel lookup in (6, S, S, C) faces at unit directions: (N, C)."""
    size = faces.shape[1]
    face, a, b = cube_face_coords(dirs)
    col = np.clip(((a + 1.0) / 2.0 * size).astype(np.intp), 0, size - 1)
    row = np.clip(((1.0 - b) / 2.0 * size).astype(np.intp), 0, size - 1)
    return faces[face, row, col]


def cube_lookup(padded: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Bilinear radiance at unit directions from padded cube faces: (N, C)."""
    size = padded.shape[1] - 2
    face, a, b = cube_face_coords(dirs)
    col = (a + 1.0) / 2.0 * size - 0.5 + 1.0
    row = (1.0 - b) / 2.0 * size - 0.5 + 1.0
    out = np.empty((len(dirs), padded.shape[3]), dtype=np.float64)
    for f in range(6):
        sel = face == f
        if sel.any():
            out[sel] = bilinear(padded[f], row[sel], col[sel])
    return out
