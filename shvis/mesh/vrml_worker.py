"""Child process that runs VTK's VRML importer, so a crash cannot take the caller down.

``python -m shvis.mesh.vrml_worker IN.wrl OUT.vtp`` imports every Shape, applies each
actor's transform to its points and normals, tags cells and points with a part id (one
per Shape) and writes one triangulated PolyData. Exit status 3: nothing imported.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def convert(src: str, dst: str) -> int:
    """Import ``src`` and write the merged parts to ``dst``; returns the number of parts."""
    import numpy as np
    import pyvista as pv
    from vtkmodules.vtkIOImport import vtkVRMLImporter

    importer = vtkVRMLImporter()
    importer.SetFileName(src)
    importer.Update()
    actors = importer.GetRenderer().GetActors()
    actors.InitTraversal()
    parts = []
    for part in range(actors.GetNumberOfItems()):
        actor = actors.GetNextActor()
        mapper = actor.GetMapper()
        data = mapper.GetInput() if mapper is not None else None
        if data is None or data.GetNumberOfPoints() == 0:
            continue
        mesh = pv.wrap(data).extract_surface(algorithm=None).triangulate()
        matrix = pv.array_from_vtkmatrix(actor.GetMatrix())
        points = np.asarray(mesh.points, dtype=np.float64)
        mesh.points = points @ matrix[:3, :3].T + matrix[:3, 3]
        normals = mesh.point_data.get("Normals")
        if normals is not None and len(normals) == mesh.n_points:
            n = np.asarray(normals, dtype=np.float64) @ np.linalg.inv(matrix[:3, :3])
            mesh.point_data["Normals"] = n / np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
        mesh.cell_data["part_id"] = np.full(mesh.n_cells, part, dtype=np.int32)
        parts.append(mesh)
    if not parts:
        return 0
    merged = parts[0].merge(parts[1:], merge_points=False) if len(parts) > 1 else parts[0]
    merged.save(dst)
    return len(parts)


if __name__ == "__main__":
    sys.exit(0 if convert(sys.argv[1], sys.argv[2]) else 3)
