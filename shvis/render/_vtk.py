"""The VTK classes the render package uses, imported in one place.

Render modules take VTK classes (and VTK's numpy bridge) from here, not from
``vtkmodules`` directly, so the set of VTK modules ``shvis.render`` loads is one list:
the OpenGL mapper that takes shader replacements and custom vertex attributes, the core
actor and texture, the data-object and image types behind point data and float textures,
and the lookup table and scalar bar of the legends. ``pyvista`` is imported where it is
used; it loads no rendering module of VTK by itself.
"""

from __future__ import annotations

from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkLookupTable
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkImageData
from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
from vtkmodules.vtkRenderingCore import vtkActor, vtkTexture
from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLPolyDataMapper

__all__ = [
    "numpy_to_vtk",
    "vtkActor",
    "vtkDataObject",
    "vtkImageData",
    "vtkLookupTable",
    "vtkOpenGLPolyDataMapper",
    "vtkScalarBarActor",
    "vtkTexture",
]
