"""Mesh files cut short: a clear ``file cut short`` error, never a crash or part of a mesh.

Every format is written whole (VTK's writers; VRML by hand), then cut: at half the file,
one or two bytes short, and at a line end (text formats: the case only counts find).
Binary PLY cut short segfaulted VTK's reader; OBJ, VTK and PLY text lost their tail
silently.
"""

import re

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.vtkIOPLY import vtkPLYWriter

from shvis.mesh import load_mesh
from tests.test_cli import run_shvis

SPHERE = pv.Sphere(theta_resolution=24, phi_resolution=24)


def vrml_text(mesh: pv.PolyData) -> str:
    """A one-Shape VRML 2.0 file of ``mesh``'s triangles."""
    points = " ".join(f"{x:.6g} {y:.6g} {z:.6g}," for x, y, z in mesh.points)
    faces = " ".join(f"{a} {b} {c} -1," for a, b, c in mesh.regular_faces)
    return (
        "#VRML V2.0 utf8\n# a sphere, by hand\nShape {\n  geometry IndexedFaceSet {\n"
        f"    coord Coordinate {{ point [ {points} ] }}\n    coordIndex [ {faces} ]\n  }}\n}}\n"
    )


def with_counts(obj: bytes, mesh: pv.PolyData) -> bytes:
    """The OBJ with the vertex and face counts in comments, as many exporters write them."""
    return f"# {mesh.n_points} vertices\n# {mesh.n_cells} faces\n".encode() + obj


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    root = tmp_path_factory.mktemp("whole")
    SPHERE.save(root / "text.ply", binary=False)
    SPHERE.save(root / "little.ply", binary=True)
    writer = vtkPLYWriter()
    writer.SetInputData(SPHERE)
    writer.SetFileName(str(root / "big.ply"))
    writer.SetFileTypeToBinary()
    writer.SetDataByteOrderToBigEndian()
    writer.Write()
    SPHERE.save(root / "plain.obj")
    (root / "counted.obj").write_bytes(with_counts((root / "plain.obj").read_bytes(), SPHERE))
    SPHERE.save(root / "binary.stl", binary=True)
    SPHERE.save(root / "text.stl", binary=False)
    SPHERE.save(root / "text.vtk", binary=False)
    SPHERE.save(root / "binary.vtk", binary=True)
    (root / "scene.wrl").write_text(vrml_text(SPHERE))
    return root


def cut(good, tmp_path, name: str, keep) -> tuple:
    """``name`` cut to ``keep(data)`` bytes in ``tmp_path``: (path, whole data, kept)."""
    data = (good / name).read_bytes()
    n = keep(data)
    path = tmp_path / f"cut-{name}"
    path.write_bytes(data[:n])
    return path, data, n


def half(data: bytes) -> int:
    return len(data) // 2


def line_end_at_half(data: bytes) -> int:
    """Just after the first line end past half the file."""
    return data.index(b"\n", len(data) // 2) + 1


def line_end_in_the_faces(data: bytes) -> int:
    """Just after the first line end past 85 % of the file (an OBJ's faces come last)."""
    return data.index(b"\n", len(data) * 85 // 100) + 1


def bytes_message(path, data, n) -> str:
    return re.escape(f"{path}: file cut short: {n} of {len(data)} bytes")


def stl_message(path, data, n) -> str:
    return (
        re.escape(f"{path}: not an ASCII STL")
        + r".*"
        + re.escape(f"file cut short: {n} of {len(data)} bytes")
    )


def last_line_message(path, data, n) -> str:
    return (
        re.escape(f"{path}: file cut short: its last line (")
        + r".*"
        + re.escape(f") has no line end, {n} bytes")
    )


CASES = [
    ("little.ply", half, bytes_message),
    ("little.ply", lambda d: len(d) - 1, bytes_message),
    ("big.ply", half, bytes_message),
    ("big.ply", lambda d: len(d) - 1, bytes_message),
    (  # the header only: no list counts to walk
        "big.ply",
        lambda d: d.index(b"end_header") + 11,
        lambda path, data, n: re.escape(f"{path}: file cut short: 0 of 1056 face elements"),
    ),
    ("text.ply", half, last_line_message),
    ("text.ply", lambda d: len(d) - 2, last_line_message),  # the last index cut
    ("plain.obj", half, last_line_message),
    ("plain.obj", lambda d: len(d) - 2, last_line_message),
    ("binary.stl", half, stl_message),
    ("binary.stl", lambda d: len(d) - 1, stl_message),
    ("binary.vtk", half, None),  # bytes through the section that ran out, below
    ("text.vtk", half, last_line_message),
]


@pytest.mark.parametrize("name, keep, message", CASES)
def test_a_file_cut_short_says_how_short(good, tmp_path, name, keep, message):
    path, data, n = cut(good, tmp_path, name, keep)
    expected = (
        message(path, data, n)
        if message
        else re.escape(f"{path}: file cut short: {n} of ") + r"\d+ bytes"
    )
    with pytest.raises(ValueError, match=expected):
        load_mesh(path, warn=False)


def test_an_ascii_ply_cut_at_a_line_end_counts_its_lines(good, tmp_path):
    path, data, n = cut(good, tmp_path, "text.ply", line_end_at_half)
    rows = data[n:].count(b"\n")
    want = SPHERE.n_points + SPHERE.n_cells
    with pytest.raises(ValueError, match=re.escape(f"{want - rows} of {want} lines")):
        load_mesh(path, warn=False)


def test_an_obj_with_declared_counts_cut_at_a_line_end_counts_its_faces(good, tmp_path):
    path, data, n = cut(good, tmp_path, "counted.obj", line_end_in_the_faces)
    kept = len(re.findall(rb"^f ", data[:n], re.M))
    assert 0 < kept < SPHERE.n_cells
    message = f"{path}: file cut short: {kept} of {SPHERE.n_cells} faces"
    with pytest.raises(ValueError, match=re.escape(message)):
        load_mesh(path, warn=False)


def test_an_obj_whose_faces_use_missing_vertices_is_cut_short(tmp_path):
    path = tmp_path / "dangling.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 7\n")
    with pytest.raises(ValueError, match=re.escape("a face uses vertex 7 of 3 vertices")):
        load_mesh(path, warn=False)


def test_an_ascii_vtk_cut_at_a_line_end_counts_its_values(good, tmp_path):
    data = (good / "text.vtk").read_bytes()
    start = data.index(b"POINTS")
    end = data.index(b"\n", start + 200) + 1  # a few lines into the points
    path = tmp_path / "cut-points.vtk"
    path.write_bytes(data[:end])
    have = len(data[data.index(b"\n", start) + 1 : end].split())
    message = f"{path}: file cut short: {have} of {3 * SPHERE.n_points} values of POINTS"
    with pytest.raises(ValueError, match=re.escape(message)):
        load_mesh(path, warn=False)


def test_an_ascii_stl_without_its_endsolid_is_cut_short(good, tmp_path):
    path, data, n = cut(good, tmp_path, "text.stl", half)
    facets = data[:n].count(b"endfacet")
    message = f"{path}: file cut short: no 'endsolid' line at its end ({facets} complete facets"
    with pytest.raises(ValueError, match=re.escape(message)):
        load_mesh(path, warn=False)


@pytest.mark.parametrize("keep", [half, lambda d: len(d) - 3])
def test_a_vrml_file_ending_inside_a_node_is_cut_short(good, tmp_path, keep):
    path, data, n = cut(good, tmp_path, "scene.wrl", keep)
    with pytest.raises(ValueError, match=re.escape(f"{path}: file cut short: it ends inside")):
        load_mesh(path, warn=False)


@pytest.mark.parametrize(
    "name",
    ["text.ply", "little.ply", "big.ply", "plain.obj", "counted.obj", "binary.stl", "text.stl"]
    + ["text.vtk", "binary.vtk", "scene.wrl"],
)
def test_the_whole_files_still_load(good, name):
    mesh = load_mesh(good / name, warn=False)
    assert mesh.n_cells == SPHERE.n_cells
    np.testing.assert_allclose(mesh.bounds, SPHERE.bounds, atol=1e-5)


@pytest.mark.parametrize(
    "name, keep",
    [("little.ply", half), ("big.ply", lambda d: len(d) - 1), ("plain.obj", half)]
    + [("binary.stl", half), ("text.vtk", half), ("scene.wrl", half)],
)
def test_bake_says_file_cut_short_and_exits_without_a_crash(good, tmp_path, name, keep):
    path, _, _ = cut(good, tmp_path, name, keep)
    res = run_shvis("bake", str(path), "-o", str(tmp_path / "out.vtp"), "--lmax", "1")
    assert res.returncode not in (0, 139, -11), res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and path.name in lines[0] and "file cut short" in lines[0], res.stderr
