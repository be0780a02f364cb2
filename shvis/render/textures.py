"""Float textures for the shaders: linear values passed to GLSL as they are."""

from __future__ import annotations

import numpy as np

from shvis.lighting.environment import Environment
from shvis.render._vtk import numpy_to_vtk, vtkImageData, vtkTexture


def float_texture(rows: np.ndarray, interpolate: bool = False, repeat: bool = False) -> vtkTexture:
    """A float32 texture of an (H, W, C) array, row 0 at the texture's bottom (v = 0).

    ``SetColorModeToDirectScalars`` keeps the values unmapped (HDR above 1 included); no
    mipmaps. ``interpolate`` picks linear filtering, ``repeat`` wrapping in u and v.
    """
    data = np.ascontiguousarray(rows, dtype=np.float32)
    h, w, c = data.shape
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    image.GetPointData().SetScalars(numpy_to_vtk(data.reshape(-1, c), deep=True))
    texture = vtkTexture()
    texture.SetInputData(image)
    texture.SetColorModeToDirectScalars()
    texture.SetInterpolate(interpolate)
    texture.SetRepeat(repeat)
    texture.MipmapOff()
    return texture


def latlong_texture(env: Environment, width: int | None = None) -> vtkTexture:
    """A linear float RGB texture of the lat-long map (rows flipped: VTK is bottom-up)."""
    lat = env if env.kind == "latlong" else env.to_latlong(width)
    return float_texture(lat.data[::-1], interpolate=True, repeat=True)
