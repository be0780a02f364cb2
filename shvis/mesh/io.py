"""Loading meshes for baking: VRML 2.0, PLY, OBJ, STL, VTK/VTP -> triangulated PolyData.

The result always has point normals (``"Normals"``, unit, from the file when it has them,
else angle-weighted) and an integer ``"part_id"`` per point and per cell (VRML Shapes, OBJ
groups, STL solids; 0 otherwise). Points shared by two parts are duplicated, so per-part
normals survive. PLY and VTK/VTP files keep their vertex order and count (vertex-by-vertex
comparison with other tools); other formats may be re-indexed by their readers.

VRML goes through VTK's importer in a child process (:mod:`shvis.mesh.vrml_worker`): the
importer segfaults on some files and imports nothing from files with unknown fields; then
shvis' own reader (:mod:`shvis.mesh.vrml`) takes the file, with a :class:`MeshWarning`
naming what it skipped. VTK's importer ignores ``ccw FALSE`` (clockwise faces) and
``solid FALSE`` (two-sided faces), so files that say either go to shvis' reader
directly, which honours both. Other formats go through VTK's readers quietly
(:mod:`shvis.mesh.vtk_readers`): their complaints end up in the ``ValueError``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pyvista as pv
from vtkmodules.util.numpy_support import vtk_to_numpy

from shvis.mesh.normals import MeshReport, diagnose, vertex_normals
from shvis.mesh.orient import ORIENT_MODES, to_y_up
from shvis.mesh.orient import orient as orient_shells
from shvis.mesh.truncation import check_vrml_text
from shvis.mesh.twin_sheets import separate_twin_sheets
from shvis.mesh.vrml import read_text, read_vrml
from shvis.mesh.vtk_readers import read_mesh_file

MESH_SUFFIXES = (".wrl", ".vrml", ".ply", ".obj", ".stl", ".vtk", ".vtp")
ORDER_PRESERVING = (".ply", ".vtk", ".vtp")
VRML_TIMEOUT_S = 300
#: Geometry fields VTK's VRML importer drops: clockwise faces, two-sided faces.
_WINDING_FLAGS = re.compile(r"\b(ccw|solid)[\s,]+FALSE\b")


class MeshWarning(UserWarning):
    """A mesh loaded, but with degenerate faces, zero or flipped normals, or open edges."""


def load_mesh(
    path: Path | str, orient: str = "auto", up: str = "y", warn: bool = True
) -> pv.PolyData:
    """Read a mesh file into a triangulated PolyData with ``Normals`` and ``part_id``.

    ``orient`` and ``up`` are those of :mod:`shvis.mesh.orient`: shells wound inward
    are turned right side out by default (with a :class:`MeshWarning` naming how many
    and their parts); ``up="z"`` brings Z-up data into the Y-up world.

    Raises ``FileNotFoundError`` or ``ValueError`` naming the file for missing, unknown,
    unreadable, cut short (``file cut short: N of M bytes``, see
    :mod:`shvis.mesh.truncation`), empty (no faces), or non-finite input. Problems that
    do not stop a bake
    (degenerate triangles, zero or flipped normals, non-manifold edges) are counted in
    ``mesh.field_data["report"]`` and in a :class:`MeshWarning`. What the warning says is
    also kept, line by line, in :func:`warnings_of` -- with ``warn=False`` only there (a
    worker thread reports it itself: Python's warning filters are process-wide).
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise ValueError(
            f"{path}: unknown mesh type {suffix!r}; expected one of {', '.join(MESH_SUFFIXES)}"
        )
    if suffix in (".wrl", ".vrml"):
        raw, note = _read_vrml(path)
    else:
        raw, note = read_mesh_file(path), None
    mesh = prepare_mesh(
        raw, str(path), keep_order=suffix in ORDER_PRESERVING, orient=orient, up=up, warn=warn
    )
    if note is not None:
        mesh.field_data["warnings"] = [note, *warnings_of(mesh)]
        if warn:
            warnings.warn(note, MeshWarning, stacklevel=2)
    return mesh


def warnings_of(mesh: pv.PolyData) -> list[str]:
    """What loading ``mesh`` warned about (empty when nothing), one string per warning."""
    if "warnings" not in mesh.field_data:
        return []
    return [str(line) for line in mesh.field_data["warnings"]]


def _read_vrml(path: Path) -> tuple[pv.DataSet, str | None]:
    """VTK's importer (in a child process) where it imports something, else shvis' reader.

    Returns the geometry and, when shvis' reader took the file, the warning to give.
    """
    # empty, VRML 1.0, no header or cut short: say so before starting anything
    text = read_text(path)
    check_vrml_text(path, text)
    flags = sorted({f"{m.group(1)} FALSE" for m in _WINDING_FLAGS.finditer(text)})
    if flags:
        why = f"the file says {' and '.join(flags)}, which VTK's VRML importer ignores"
    else:
        try:
            return _import_with_vtk(path), None
        except _NothingImported as exc:
            why = str(exc)
    mesh, notes = read_vrml(path)
    note = f"{path}: {why}; read with shvis' VRML reader" + (
        f" (skipped {'; '.join(notes)})" if notes else ""
    )
    return mesh, note


class _NothingImported(Exception):
    """VTK's importer crashed or found no geometry: the reason, for the warning."""


def _import_with_vtk(path: Path) -> pv.DataSet:
    with tempfile.TemporaryDirectory(prefix="shvis-vrml-") as tmp:
        out = Path(tmp) / "merged.vtp"
        try:
            res = subprocess.run(
                [sys.executable, "-m", "shvis.mesh.vrml_worker", str(path), str(out)],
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
            raise _NothingImported(f"VTK's VRML importer crashed (signal {-res.returncode})")
        if res.returncode == 3 or (res.returncode == 0 and not out.exists()):
            raise _NothingImported("VTK's VRML importer found no geometry")
        if res.returncode != 0:
            raise _NothingImported(f"VTK's VRML importer failed (exit {res.returncode})")
        return pv.read(out)


def prepare_mesh(
    data: pv.DataSet,
    source: str = "<mesh>",
    keep_order: bool = True,
    orient: str = "auto",
    up: str = "y",
    warn: bool = True,
) -> pv.PolyData:
    """Triangulate, validate, split shared part points, orient, and attach normals and a report.

    Normals are the point data's active normals (``Normals``), as VTK's filters expect.
    The :class:`MeshWarning` (given unless ``warn`` is False) is kept in
    :func:`warnings_of` either way.
    """
    if orient not in ORIENT_MODES:
        raise ValueError(f"orient must be one of {', '.join(ORIENT_MODES)}, got {orient!r}")
    surface = data if isinstance(data, pv.PolyData) else data.extract_surface(algorithm=None)
    _check_polygons(surface, source)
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
    two_sided = tri.cell_data.get("two_sided")
    faces, normals, orientation = orient_shells(
        points,
        faces,
        normals,
        orient,
        parts=cell_part,
        two_sided=None if two_sided is None else np.asarray(two_sided, dtype=bool),
    )
    points, twins = separate_twin_sheets(points, normals)
    report = diagnose(points, faces, normals, from_file)
    mesh = pv.PolyData(points, np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    mesh.point_data["Normals"] = normals
    mesh.point_data.active_normals_name = "Normals"
    mesh.field_data["flipped_shells"] = [orientation.flipped_shells]
    mesh.field_data["inward_shells"] = [orientation.inward_shells]
    mesh.point_data["part_id"] = point_part.astype(np.int32)
    mesh.cell_data["part_id"] = cell_part.astype(np.int32)
    if two_sided is not None:
        mesh.cell_data["two_sided"] = np.asarray(two_sided, dtype=np.uint8)
    _attach_report(mesh, report, source)
    lines = report.warnings()
    lines.extend(orientation.warnings(orient))
    lines.extend(twins.warnings())
    if lines:
        message = f"{source}: " + "; ".join(lines)
        mesh.field_data["warnings"] = [message]
        if warn:
            warnings.warn(message, MeshWarning, stacklevel=3)
    return mesh


def _check_polygons(surface: pv.PolyData, source: str) -> None:
    """Refuse polygons with fewer than 3 vertices: readers leave them where a file ends early."""
    offsets = vtk_to_numpy(surface.GetPolys().GetOffsetsArray())
    sizes = np.diff(offsets) if offsets.size else np.zeros(0, int)
    short = int((sizes < 3).sum())
    if short:
        raise ValueError(
            f"{source}: {short} of {len(sizes)} faces have fewer than 3 vertices "
            "(a truncated file?)"
        )


def _triangles(tri: pv.PolyData, source: str) -> np.ndarray:
    """(F, 3) vertex indices of a triangulated PolyData; lines and vertices are dropped."""
    if tri.n_faces == 0:
        raise ValueError(
            f"{source}: the mesh has no faces (a point cloud, lines only, or a file cut short)"
        )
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
