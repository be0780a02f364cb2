"""Cube-map image layouts: detection from the shape, splitting into faces, assembling.

Layouts of one image (faces as defined in :mod:`shvis.lighting.frames`):

``"latlong"``        W = 2 H.
``"hcross"``         4 x 3 faces:   row 0: +Y above -Z; row 1: -X -Z +X +Z; row 2: -Y.
``"vcross"``         3 x 4 faces:   row 0: +Y; row 1: -X -Z +X; row 2: -Y; row 3: +Z turned
                     by 180 degrees (its top edge meets -Y), as HDR Shop writes it.
``"vstrip"``         1 x 6 faces top to bottom, ``+X -X +Y -Y +Z -Z`` (the thesis' 256 x 1536).
``"hstrip"``         6 x 1 faces left to right in the same order.
A list of six files (in face order) is the layout ``"faces"``.
"""

from __future__ import annotations

import numpy as np

LAYOUTS: tuple[str, ...] = ("latlong", "hcross", "vcross", "vstrip", "hstrip")
#: The layouts of a cube map in one image (all but lat-long).
CUBE_LAYOUTS: tuple[str, ...] = tuple(layout for layout in LAYOUTS if layout != "latlong")

# (row, column, quarter turns counter-clockwise) of each face in its layout grid.
_GRIDS: dict[str, tuple[tuple[int, int], dict[int, tuple[int, int, int]]]] = {
    "hcross": (
        (3, 4),
        {2: (0, 1, 0), 1: (1, 0, 0), 5: (1, 1, 0), 0: (1, 2, 0), 4: (1, 3, 0), 3: (2, 1, 0)},
    ),
    "vcross": (
        (4, 3),
        {2: (0, 1, 0), 1: (1, 0, 0), 5: (1, 1, 0), 0: (1, 2, 0), 3: (2, 1, 0), 4: (3, 1, 2)},
    ),
    "vstrip": ((6, 1), {f: (f, 0, 0) for f in range(6)}),
    "hstrip": ((1, 6), {f: (0, f, 0) for f in range(6)}),
}


def detect_layout(height: int, width: int) -> str:
    """The layout an image of this shape must be in; ``ValueError`` for any other aspect."""
    if height <= 0 or width <= 0:
        raise ValueError(f"image has zero size ({width} x {height})")
    for layout, ((rows, cols), _) in _GRIDS.items():
        if height * cols == width * rows:
            return layout
    if width == 2 * height:
        return "latlong"
    raise ValueError(
        f"cannot tell the layout of a {width} x {height} image: not an environment map "
        "(one is lat-long 2:1, a horizontal cross 4:3, a vertical cross 3:4 or a strip of six "
        "faces 1:6 or 6:1); resample it to one of these (a 2:1 lat-long, say) to light with it"
    )


def split_faces(image: np.ndarray, layout: str) -> np.ndarray:
    """Faces (6, S, S, C) of a cube-map image in ``layout``."""
    if layout not in _GRIDS:
        raise ValueError(f"unknown cube layout {layout!r}; choose one of {', '.join(_GRIDS)}")
    (rows, cols), places = _GRIDS[layout]
    h, w = image.shape[:2]
    if h * cols != w * rows:
        raise ValueError(f"a {layout} image needs {cols}:{rows} aspect, got {w} x {h}")
    size = h // rows
    faces = np.empty((6, size, size, image.shape[2]), dtype=image.dtype)
    for face, (r, c, turns) in places.items():
        tile = image[r * size : (r + 1) * size, c * size : (c + 1) * size]
        faces[face] = np.rot90(tile, k=-turns)
    return faces


def assemble_faces(faces: np.ndarray, layout: str) -> np.ndarray:
    """One image in ``layout`` from (6, S, S, C) faces; unused cross cells are zero."""
    if layout not in _GRIDS:
        raise ValueError(f"unknown cube layout {layout!r}; choose one of {', '.join(_GRIDS)}")
    (rows, cols), places = _GRIDS[layout]
    size = faces.shape[1]
    image = np.zeros((rows * size, cols * size, faces.shape[3]), dtype=faces.dtype)
    for face, (r, c, turns) in places.items():
        image[r * size : (r + 1) * size, c * size : (c + 1) * size] = np.rot90(faces[face], k=turns)
    return image
