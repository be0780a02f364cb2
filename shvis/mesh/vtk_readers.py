"""VTK's mesh readers, run quietly: their messages become one line in shvis' error.

:func:`read_mesh_file` keeps the reader's messages (:mod:`shvis.vtk_messages`), so VTK
prints nothing, and raises a ``ValueError`` naming the file and the first useful line.

Checks VTK does not make (or words badly) come first: an empty file, a PLY without its
``ply`` magic word, a binary STL whose size disagrees with its triangle count, a file cut
short (:mod:`shvis.mesh.truncation`: VTK's PLY reader segfaults on a binary one, other
readers return part of the mesh without a word).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.mesh.truncation import check_complete
from shvis.vtk_messages import captured_vtk_messages, useful_lines

FORMAT_NAMES = {".ply": "PLY", ".obj": "OBJ", ".stl": "STL", ".vtk": "VTK", ".vtp": "VTP"}


def _reader_for(suffix: str):
    if suffix == ".ply":
        from vtkmodules.vtkIOPLY import vtkPLYReader

        return vtkPLYReader()
    if suffix == ".obj":
        from vtkmodules.vtkIOGeometry import vtkOBJReader

        return vtkOBJReader()
    if suffix == ".stl":
        from vtkmodules.vtkIOGeometry import vtkSTLReader

        reader = vtkSTLReader()
        reader.ScalarTagsOn()  # one label per solid
        return reader
    if suffix == ".vtp":
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

        return vtkXMLPolyDataReader()
    if suffix == ".vtk":
        from vtkmodules.vtkIOLegacy import vtkDataSetReader

        return vtkDataSetReader()
    raise ValueError(f"no VTK mesh reader for {suffix!r}")


def read_mesh_file(path: Path) -> pv.DataSet:
    """Read a PLY, OBJ, STL, VTK or VTP file with VTK, printing nothing.

    Raises ``ValueError`` naming ``path`` and what is wrong (empty file, not this format,
    ``file cut short: N of M bytes``, the reader's own message) instead of letting VTK
    print to stderr (or crash).
    """
    suffix = path.suffix.lower()
    kind = FORMAT_NAMES.get(suffix, suffix)
    check_header(path, suffix)
    check_complete(path, path.read_bytes())
    reader = _reader_for(suffix)
    reader.SetFileName(str(path))
    with captured_vtk_messages() as messages:
        reader.Update()
        data = reader.GetOutput()  # the legacy reader makes its output object here
    useful = useful_lines(messages)
    if useful or data is None:
        reason = useful[0] if useful else "the reader returned nothing"
        raise ValueError(f"{path}: unreadable {kind} file: {reason}")
    mesh = pv.wrap(data)
    if isinstance(mesh, pv.MultiBlock):
        mesh = mesh.combine()
    for label in ("STLSolidLabeling", "GroupIds"):
        if label in mesh.cell_data:
            mesh.cell_data["part_id"] = np.asarray(mesh.cell_data[label], int)
    return mesh


def check_header(path: Path, suffix: str) -> None:
    """Refuse empty files and files whose first bytes are not the format's."""
    size = path.stat().st_size
    with path.open("rb") as handle:
        head = handle.read(4096)
    if not head.strip():
        raise ValueError(f"{path}: empty file")
    if suffix == ".ply" and not head.startswith(b"ply"):
        raise ValueError(f"{path}: not a PLY file (it does not start with 'ply')")
    if suffix == ".stl" and not head.lstrip().lower().startswith(b"solid") and len(head) >= 84:
        triangles = int(np.frombuffer(head[80:84], "<u4")[0])
        need = 84 + 50 * triangles
        if size < need:
            raise ValueError(
                f"{path}: not an ASCII STL (no 'solid' line) and a truncated or corrupt "
                f"binary STL, file cut short: {size} of {need} bytes ({triangles} triangles "
                "promised)"
            )
        if size != need:
            raise ValueError(
                f"{path}: not an ASCII STL (no 'solid' line) and a corrupt binary STL: its "
                f"header promises {triangles} triangles ({need} bytes), the file has {size}"
            )
