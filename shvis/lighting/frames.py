"""Pixel <-> direction mappings of lat-long and cube maps, in the environment's own frame.

Frame (docs/conventions.md): right-handed, +Y up. World directions are obtained from these
by the environment's orientation (:class:`shvis.lighting.Environment`).

Lat-long
    Pixel (row ``i``, column ``j``) of an H x W image covers ``theta in [i, i+1] pi / H``
    from +Y and ``u in [j, j+1] / W``; ``d = (sin t sin 2 pi u, cos t, -sin t cos 2 pi u)``.
    The left edge looks down -Z, a quarter of the width +X, the centre +Z, three quarters
    -X, the top row +Y (Mitsuba 3's mapping, pixel-centred; not mirrored seen from inside).

Cube map
    Faces in the order ``+X, -X, +Y, -Y, +Z, -Z`` (``FACE_NAMES``). Each face is the view
    of a camera at the centre looking along ``forward`` with ``up`` on top and
    ``right = forward x up`` on the right -- unmirrored from inside, so neighbouring faces
    join edge to edge as in a horizontal cross ``-X -Z +X +Z``. Face pixel (row ``i``,
    column ``j``) of an S x S face has centre ``forward + a right + b up`` with
    ``a = 2 (j + 1/2) / S - 1`` and ``b = 1 - 2 (i + 1/2) / S``.
"""

from __future__ import annotations

import functools
from enum import StrEnum

import numpy as np

FACE_NAMES = ("+x", "-x", "+y", "-y", "+z", "-z")

#: (forward, up, right) per face; right = forward x up.
FACE_AXES = np.array(
    [
        [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        [[-1, 0, 0], [0, 1, 0], [0, 0, -1]],
        [[0, 1, 0], [0, 0, 1], [1, 0, 0]],
        [[0, -1, 0], [0, 0, -1], [1, 0, 0]],
        [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
        [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
    ],
    dtype=np.float64,
)


class UpAxis(StrEnum):
    """An environment file's up axis (string values: the CLI's spelling, ``up=`` arguments)."""

    Y = "y"
    Z = "z"


UP_AXES: tuple[str, ...] = tuple(axis.value for axis in UpAxis)

#: Fixed rotation for ``up="z"`` data: the image's +Y (top) becomes world +Z, its +Z
#: becomes world -Y (a right-handed turn of +90 degrees about +X).
UP_Z_ROTATION = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def latlong_theta_edges(height: int) -> np.ndarray:
    """Polar angles (from +Y) of the row edges: (height + 1,) radians."""
    return np.linspace(0.0, np.pi, height + 1)


def latlong_row_solid_angles(height: int, width: int) -> np.ndarray:
    """Exact solid angle of one texel of each row: ``(2 pi / W)(cos t_i - cos t_i+1)``."""
    c = np.cos(latlong_theta_edges(height))
    return (2.0 * np.pi / width) * (c[:-1] - c[1:])


def latlong_directions(height: int, width: int) -> np.ndarray:
    """Texel-centre directions of an H x W lat-long map: (H, W, 3) float64."""
    theta = (np.arange(height) + 0.5) * np.pi / height
    u = (np.arange(width) + 0.5) / width
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    su, cu = np.sin(2 * np.pi * u)[None, :], np.cos(2 * np.pi * u)[None, :]
    return np.stack(np.broadcast_arrays(st * su, ct * np.ones_like(su), -st * cu), axis=-1)


def latlong_pixel_coords(
    dirs: np.ndarray, height: int, width: int
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous (row, column) of unit directions, texel centres at integers.

    Rows run from -0.5 (the +Y pole) to H - 0.5; columns from -0.5 to W - 0.5, wrapping.
    """
    theta = np.arccos(np.clip(dirs[:, 1], -1.0, 1.0))
    u = np.mod(np.arctan2(dirs[:, 0], -dirs[:, 2]) / (2.0 * np.pi), 1.0)
    return theta / np.pi * height - 0.5, u * width - 0.5


def cube_face_coords(dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Face index and face-plane coordinates ``(a, b)`` in [-1, 1] of unit directions."""
    axis = np.argmax(np.abs(dirs), axis=1)
    sign_neg = dirs[np.arange(len(dirs)), axis] < 0
    face = 2 * axis + sign_neg
    fwd, up, right = (FACE_AXES[face, k] for k in range(3))
    t = np.einsum("ij,ij->i", dirs, fwd)
    return face, np.einsum("ij,ij->i", dirs, right) / t, np.einsum("ij,ij->i", dirs, up) / t


@functools.lru_cache(maxsize=8)
def cube_directions(size: int) -> np.ndarray:
    """Unit texel-centre directions of every face: (6, S, S, 3) float64 (read-only, cached)."""
    c = 2.0 * (np.arange(size) + 0.5) / size - 1.0
    a, b = np.meshgrid(c, -c)  # rows top-down: b from +1 to -1
    fwd, up, right = FACE_AXES[:, 0], FACE_AXES[:, 1], FACE_AXES[:, 2]
    d = (
        fwd[:, None, None, :]
        + a[None, :, :, None] * right[:, None, None, :]
        + b[None, :, :, None] * up[:, None, None, :]
    )
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    d.setflags(write=False)
    return d


@functools.lru_cache(maxsize=8)
def cube_texel_solid_angles(size: int) -> np.ndarray:
    """Exact solid angle of each texel of one face: (S, S); every face is the same.

    ``Omega = F(a1, b1) - F(a0, b1) - F(a1, b0) + F(a0, b0)`` with
    ``F(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1))``; a face sums to 4 pi / 6.
    """
    e = np.linspace(-1.0, 1.0, size + 1)
    x, y = np.meshgrid(e, e)
    f = np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))
    omega = f[1:, 1:] - f[1:, :-1] - f[:-1, 1:] + f[:-1, :-1]
    omega.setflags(write=False)
    return omega


def cube_face_size_for(latlong_width: int) -> int:
    """Thesis eq. 6.1: face width ``floor(W / 4)``, rounded down to a power of two."""
    if latlong_width < 4:
        raise ValueError(f"a lat-long map needs a width of at least 4, got {latlong_width}")
    return 1 << int(np.floor(np.log2(latlong_width // 4)))
