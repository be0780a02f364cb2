"""``shvis.mesh``: meshes as they come -- readers, normals, orientation, generated scenes, rays.

Data form: a triangle ``pyvista.PolyData`` with point ``Normals`` (N, 3) float64 unit
vectors (zero at dead vertices) and integer ``part_id`` per point and cell, in the file's
frame turned Y-up (:mod:`~shvis.mesh.io`). :func:`load_mesh` reads every format behind one
call (VRML in a child process, :mod:`~shvis.mesh.vrml_worker`); :mod:`~shvis.mesh.rays`
holds the one Embree scene wrapper and the one ray-origin rule every ray caster uses.
Nothing here touches OpenGL or Qt.
"""

from shvis.mesh.io import MeshWarning, load_mesh, prepare_mesh

__all__ = ["MeshWarning", "load_mesh", "prepare_mesh"]
