"""``shvis.bake``: meshes, Embree ray casting, SH transfer / AO / bent normals, the cache.

Nothing here touches OpenGL (pyvista's core and VTK's I/O only).
"""

from shvis.bake.cache import bake_cached, load_baked, save_baked
from shvis.bake.mesh_io import MeshWarning, load_mesh, prepare_mesh
from shvis.bake.reference import ReferenceIrradiance, reference_irradiance
from shvis.bake.settings import MODES, SCHEMES, BakeSettings, settings_of, transfer_of
from shvis.bake.shade import shade
from shvis.bake.transfer import BakeCancelled, bake

__all__ = [
    "MODES",
    "SCHEMES",
    "BakeCancelled",
    "BakeSettings",
    "MeshWarning",
    "ReferenceIrradiance",
    "bake",
    "bake_cached",
    "load_baked",
    "load_mesh",
    "prepare_mesh",
    "reference_irradiance",
    "save_baked",
    "settings_of",
    "shade",
    "transfer_of",
]
