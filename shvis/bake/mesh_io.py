"""Loading meshes for baking: VRML 2.0, PLY, OBJ, STL, VTK/VTP -> triangulated PolyData.

The result always has point normals (``"Normals"``, unit, from the file when it has them,
else angle-weighted) and an integer ``"part_id"`` per point and per cell (VRML Shapes, OBJ
groups, STL solids; 0 otherwise). Points shared by two parts are duplicated, so per-part
normals survive. PLY and VTK/VTP files keep their vertex order and count (vertex-by-vertex
comparison with other tools); other formats may be re-indexed by their readers.

VRML goes through VTK's importer in a child process (:mod:`shvis.bake.vrml_worker`): the
importer segfaults on some files and imports nothing from files with unknown fields; both
become a ``ValueError`` naming the file.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pyvista as pv

from shvis.bake.normals import MeshReport, diagnose, vertex_normals
from shvis.bake.orient import ORIENT_MODES, to_y_up
from shvis.bake.orient import orient as orient_shells

MESH_SUFFIXES = (".wrl", ".vrml", ".ply", ".obj", ".stl", ".vtk", ".vtp")
ORDER_PRESERVING = (".ply", ".vtk", ".vtp")
VRML_TIMEOUT_S = 300


class MeshWarning(UserWarning):
    """A mesh loaded, but with degenerate faces, zero or flipped normals, or open edges."""


def load_mesh(path: Path | str, orient: str = "auto", up: str = "y") -> pv.PolyData:
    """Read a mesh file into a triangulated PolyData with ``Normals`` and ``part_id``.

    ``orient`` and ``up`` are those of :mod:`shvis.bake.orient`: closed shells wound
    inward are turned right side out by default (with a :class:`MeshWarning` saying how
    many); ``up="z"`` brings Z-up data into the Y-up world.

    Raises ``FileNotFoundError`` or ``ValueError`` naming the file for missing, unknown,
    unreadable, empty (no faces), or non-finite input. Problems that do not stop a bake
    (degenerate triangles, zero or flipped normals, non-manifold edges) are counted in
    ``mesh.field_data["report"]`` and in a :class:`MeshWarning`.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise ValueError(
            f"{path}: unknown mesh type {suffix!r}; expected one of {', '.join(MESH_SUFFIXES)}"
        )
    raw = _read_vrml(path) if suffix in (".wrl", ".vrml") else _read_with_vtk(path, suffix)
    return prepare_mesh(raw, str(path), keep_order=suffix in ORDER_PRESERVING, orient=orient, up=up)


def _read_with_vtk(path: Path, suffix: str) -> pv.DataSet:
    try:
        if suffix == ".stl":
            from vtkmodules.vtkIOGeometry import vtkSTLReader

            reader = vtkSTLReader()
            reader.SetFileName(str(path))
            reader.ScalarTagsOn()  # one label per solid
            reader.Update()
            data = pv.wrap(reader.GetOutput())
            if "STLSolidLabeling" in data.cell_data:
                data.cell_data["part_id"] = np.asarray(data.cell_data["STLSolidLabeling"], int)
        else:
            data = pv.read(str(path))
            if "GroupIds" in data.cell_data:
                data.cell_data["part_id"] = np.asarray(data.cell_data["GroupIds"], int)
    except Exception as exc:  # VTK readers raise a variety of errors
        raise ValueError(f"{path}: unreadable {suffix} file ({exc})") from exc
    if isinstance(data, pv.MultiBlock):
        data = data.combine()
    return data


def _read_vrml(path: Path) -> pv.DataSet:
    with tempfile.TemporaryDirectory(prefix="shvis-vrml-") as tmp:
        out = Path(tmp) / "merged.vtp"
        try:
            res = subprocess.run(
                [sys.executable, "-m", "shvis.bake.vrml_worker", str(path), str(out)],
                capture_output=True,
                text=True,
                timeout=VRML_TIMEOUT_S,
                env=os.environ.copy(),
            )
        except subprocess.TimeoutExpired as exc:
            raise ValueError(
                f"{path}: VTK's VRML importer did not finish in {VRML_TIMEOUT_S} s"
            ) from exc
        if res.returncode < 0:
            raise ValueError(
                f"{path}: VTK's VRML importer crashed (signal {-res.returncode}); "
                "the file may use nodes it cannot read"
            )
        if res.returncode == 3 or (res.returncode == 0 and not out.exists()):
            raise ValueError(
                f"{path}: VTK's VRML importer found no geometry (it imports "
                "nothing from files with fields it does not know)"
            )
        if res.returncode != 0:
            last = (res.stderr.strip().splitlines() or ["unknown error"])[-1]
            raise ValueError(f"{path}: VRML import failed: {last}")
        return pv.read(out)


def prepare_mesh(
    data: pv.DataSet,
    source: str = "<mesh>",
    keep_order: bool = True,
    orient: str = "auto",
    up: str = "y",
) -> pv.PolyData:
    """Triangulate, validate, split shared part points, orient, and attach normals and a report.

    Normals are the point data's active normals (``Normals``), as VTK's filters expect.
    """
    if orient not in ORIENT_MODES:
        raise ValueError(f"orient must be one of {', '.join(ORIENT_MODES)}, got {orient!r}")
    surface = data if isinstance(data, pv.PolyData) else data.extract_surface(algorithm=None)
    n_points = surface.n_points
    tri = surface.triangulate()
    faces = _triangles(tri, source)
    points = np.asarray(tri.points, dtype=np.float64)
    if not np.all(np.isfinite(points)):
        bad = int((~np.isfinite(points).all(axis=1)).sum())
        raise ValueError(f"{source}: {bad} vertices have NaN or infinite coordinates")
    cell_part = np.asarray(tri.cell_data.get("part_id", np.zeros(len(faces), int)), dtype=np.int64)
    file_normals = tri.point_data.get("Normals")
    normals = None
    if file_normals is not None and len(file_normals) == len(points):
        normals = np.asarray(file_normals, dtype=np.float64)
    if len(np.unique(cell_part)) > 1:
        points, faces, point_part, index = _split_parts(points, faces, cell_part)
        normals = normals[index] if normals is not None else None
    else:
        point_part = np.full(len(points), int(cell_part[0]) if len(cell_part) else 0)
        if keep_order and len(points) != n_points:
            raise ValueError(
                f"{source}: triangulation changed the vertex count ({n_points} -> {len(points)})"
            )
    from_file = normals is not None
    if from_file:
        norm = np.linalg.norm(normals, axis=1)
        normals = np.where(norm[:, None] > 0, normals / np.maximum(norm, 1e-300)[:, None], 0.0)
    else:
        normals = vertex_normals(points, faces)
    points, normals = to_y_up(points, normals, up)
    faces, normals, orientation = orient_shells(points, faces, normals, orient)
    report = diagnose(points, faces, normals, from_file)
    mesh = pv.PolyData(points, np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    mesh.point_data["Normals"] = normals
    mesh.point_data.active_normals_name = "Normals"
    mesh.field_data["flipped_shells"] = [orientation.flipped_shells]
    mesh.field_data["inward_shells"] = [orientation.inward_closed_shells]
    mesh.point_data["part_id"] = point_part.astype(np.int32)
    mesh.cell_data["part_id"] = cell_part.astype(np.int32)
    _attach_report(mesh, report, source)
    lines = report.warnings()
    said = orientation.warning(orient)
    if said:
        lines.append(said)
    if lines:
        warnings.warn(f"{source}: " + "; ".join(lines), MeshWarning, stacklevel=3)
    return mesh


def _triangles(tri: pv.PolyData, source: str) -> np.ndarray:
    """(F, 3) vertex indices of a triangulated PolyData; lines and vertices are dropped."""
    if tri.n_faces == 0:
        raise ValueError(f"{source}: the mesh has no faces (a point cloud or lines only)")
    if tri.n_lines or tri.n_verts:
        tri = tri.extract_cells(np.arange(tri.n_cells)[tri.celltypes == 5]).extract_surface(
            algorithm=None
        )
    return np.asarray(tri.regular_faces, dtype=np.int64)


def _split_parts(points, faces, cell_part):
    """Duplicate vertices used by several parts; returns new arrays and the source index."""
    new_points, new_faces, point_part, index = [], [], [], []
    offset = 0
    for part in np.unique(cell_part):
        f = faces[cell_part == part]
        used, inverse = np.unique(f, return_inverse=True)
        new_points.append(points[used])
        new_faces.append(inverse.reshape(f.shape) + offset)
        point_part.append(np.full(len(used), part))
        index.append(used)
        offset += len(used)
    # faces must stay in their original order so cell data lines up
    order = np.argsort(np.argsort(cell_part, kind="stable"), kind="stable")
    return (
        np.vstack(new_points),
        np.vstack(new_faces)[order],
        np.concatenate(point_part),
        np.concatenate(index),
    )


def _attach_report(mesh: pv.PolyData, report: MeshReport, source: str) -> None:
    mesh.field_data["source"] = [source]
    for name in (
        "degenerate_triangles",
        "zero_normals",
        "flipped_normals",
        "non_manifold_edges",
        "boundary_edges",
    ):
        mesh.field_data[name] = [getattr(report, name)]
    mesh.field_data["normals_from_file"] = [int(report.normals_from_file)]


def report_of(mesh: pv.PolyData) -> MeshReport:
    """The :class:`MeshReport` stored by :func:`prepare_mesh`."""
    fd = mesh.field_data
    return MeshReport(
        mesh.n_points,
        mesh.n_cells,
        int(fd["degenerate_triangles"][0]),
        int(fd["zero_normals"][0]),
        int(fd["flipped_normals"][0]),
        int(fd["non_manifold_edges"][0]),
        int(fd["boundary_edges"][0]),
        bool(fd["normals_from_file"][0]),
    )
