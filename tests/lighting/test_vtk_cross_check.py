"""Cross-check against VTK's own order-2 projection (vtkSphericalHarmonics), a real oracle."""

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersGeneral import vtkSphericalHarmonics

from shvis.lighting import synthetic as S
from shvis.lighting.vtk_sh import vtk_table_from_shvis


def test_vtk_table_equals_ours_through_the_frame_relation():
    env = (S.lobe((0.3, 0.8, 0.5), 2, (1.0, 2.0, 3.0)) + S.gradient()).to_environment(256)
    h, w, _ = env.data.shape
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    image.GetPointData().SetScalars(numpy_to_vtk(env.data.reshape(-1, 3), deep=True))
    filt = vtkSphericalHarmonics()
    filt.SetInputData(image)
    filt.Update()
    table = vtk_to_numpy(filt.GetOutputDataObject(0).GetColumn(0))
    # VTK uses 6-digit constants (0.282095, ...) and float32: agreement to ~1e-5 relative
    np.testing.assert_allclose(
        table, vtk_table_from_shvis(env.project(2)), atol=2e-5 * np.abs(table).max()
    )
