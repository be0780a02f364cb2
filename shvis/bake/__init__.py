"""``shvis.bake``: baking only -- per-vertex SH transfer, AO and bent normals with Embree.

What a bake is (:mod:`~shvis.bake.settings`), its rays (:mod:`~shvis.bake.ray_plan`), the
traced run (:mod:`~shvis.bake.traced`) and its closed forms
(:mod:`~shvis.bake.closed_form`), the local and Dask drivers (:mod:`~shvis.bake.transfer`,
:mod:`~shvis.bake.distributed`), preallocated results (:mod:`~shvis.bake.bake_arrays`),
the :class:`~shvis.bake.baked.BakedMesh` layout and its ``.vtp`` cache
(:mod:`~shvis.bake.cache`), keyframes of moving parts and lights' visibility. Meshes come
from :mod:`shvis.mesh`; ``load_mesh`` and ``prepare_mesh`` are re-exported here because
the README's examples have always imported them from ``shvis.bake``.

Nothing here touches OpenGL or Qt (pyvista's core and VTK's I/O only).
"""

from shvis.bake.baked import BakedMesh, settings_of, transfer_of
from shvis.bake.cache import bake_cached, load_baked, save_baked
from shvis.bake.settings import MODES, SCHEMES, BakeMode, BakeSettings, Scheme
from shvis.bake.traced import BakeCancelled
from shvis.bake.transfer import bake
from shvis.mesh.io import MeshWarning, load_mesh, prepare_mesh

__all__ = [
    "MODES",
    "SCHEMES",
    "BakeCancelled",
    "BakeMode",
    "BakeSettings",
    "BakedMesh",
    "MeshWarning",
    "Scheme",
    "bake",
    "bake_cached",
    "load_baked",
    "load_mesh",
    "prepare_mesh",
    "save_baked",
    "settings_of",
    "transfer_of",
]
