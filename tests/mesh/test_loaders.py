"""Mesh loaders through real files written by VTK's writers/exporters or by hand."""

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.vtkIOPLY import vtkPLYWriter

from shvis.mesh import MeshWarning, load_mesh
from shvis.mesh.io import report_of
from shvis.render.offscreen import offscreen_plotter

TWO_SOLIDS = """solid a
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
endsolid a
solid b
facet normal 0 0 1
 outer loop
  vertex 0 0 1
  vertex 1 0 1
  vertex 0 1 1
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 1
  vertex 1 1 1
  vertex 0 1 1
 endloop
endfacet
endsolid b
"""

OBJ_GROUPS = """v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
g first
f 1 2 3
g second
f 2 4 3
"""


def test_vrml_from_vtk_exporter_with_two_transformed_shapes(tmp_path):
    plotter = offscreen_plotter((64, 64))
    plotter.add_mesh(pv.Sphere(radius=1.0, theta_resolution=16, phi_resolution=16))
    cube = plotter.add_mesh(pv.Cube())
    cube.SetPosition(3.0, 0.0, 0.0)
    cube.SetOrientation(0.0, 0.0, 30.0)
    plotter.export_vrml(str(tmp_path / "two.wrl"))
    plotter.close()
    mesh = load_mesh(tmp_path / "two.wrl")
    parts = np.unique(mesh.point_data["part_id"])
    assert len(parts) == 2
    cube_part = mesh.extract_points(mesh.point_data["part_id"] == parts[1], adjacent_cells=False)
    centre = np.asarray(cube_part.points).mean(axis=0)
    np.testing.assert_allclose(centre, [3.0, 0.0, 0.0], atol=1e-5)  # the transform was applied
    # the rotation too: the cube's corners lie at 30 degrees
    angles = np.degrees(np.arctan2(cube_part.points[:, 1], cube_part.points[:, 0] - 3.0))
    assert np.any(np.isclose(np.mod(angles, 90), 75, atol=1e-3))
    normals = mesh.point_data["Normals"]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)


@pytest.mark.parametrize("order", ["little", "big"])
def test_binary_ply_both_endiannesses_keep_vertex_order(tmp_path, order):
    src = pv.Sphere(theta_resolution=12, phi_resolution=10)
    src.point_data.clear()
    path = tmp_path / f"{order}.ply"
    writer = vtkPLYWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(src)
    writer.SetFileTypeToBinary()
    (
        writer.SetDataByteOrderToLittleEndian
        if order == "little"
        else writer.SetDataByteOrderToBigEndian
    )()
    writer.Write()
    mesh = load_mesh(path)
    assert mesh.n_points == src.n_points
    np.testing.assert_allclose(mesh.points, src.points, atol=1e-6)
    assert not report_of(mesh).normals_from_file
    outward = np.einsum("ij,ij->i", mesh.point_data["Normals"], mesh.points)
    assert np.all(outward > 0)


def test_ascii_ply_with_normals_and_extra_properties(tmp_path):
    text = (
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
        "property float quality\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0 0 0 1 5\n1 0 0 0 0 1 6\n0 1 0 0 0 1 7\n3 0 1 2\n"
    )
    (tmp_path / "tri.ply").write_text(text)
    mesh = load_mesh(tmp_path / "tri.ply")
    assert report_of(mesh).normals_from_file
    np.testing.assert_allclose(mesh.point_data["Normals"], [[0, 0, 1]] * 3)


def test_two_solid_ascii_stl(tmp_path):
    (tmp_path / "two.stl").write_text(TWO_SOLIDS)
    mesh = load_mesh(tmp_path / "two.stl")
    assert mesh.n_cells == 3 and mesh.n_points == 7
    assert sorted(np.unique(mesh.cell_data["part_id"])) == [0, 1]


def test_binary_stl(tmp_path):
    pv.Cube().triangulate().save(tmp_path / "cube.stl", binary=True)
    mesh = load_mesh(tmp_path / "cube.stl")
    assert mesh.n_cells == 12 and mesh.n_points == 8


def test_obj_groups_become_parts_without_shared_points(tmp_path):
    (tmp_path / "g.obj").write_text(OBJ_GROUPS)
    mesh = load_mesh(tmp_path / "g.obj")
    assert mesh.n_cells == 2
    assert mesh.n_points == 6  # the two shared vertices are duplicated per part
    np.testing.assert_array_equal(np.bincount(mesh.point_data["part_id"]), [3, 3])


def test_vtp_keeps_order(tmp_path):
    src = pv.Sphere(theta_resolution=9, phi_resolution=7)
    src.save(tmp_path / "s.vtp")
    mesh = load_mesh(tmp_path / "s.vtp")
    np.testing.assert_array_equal(mesh.points, src.points)


def test_problems_are_counted_and_warned(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 0], [2, 2, 0], [2, 2, 0]], float)
    faces = np.array([3, 0, 1, 2, 3, 3, 4, 5])
    pv.PolyData(pts, faces).save(tmp_path / "degen.vtp")
    with pytest.warns(MeshWarning, match="degenerate"):
        mesh = load_mesh(tmp_path / "degen.vtp")
    report = report_of(mesh)
    assert report.degenerate_triangles == 1 and report.zero_normals == 3
    flipped = pv.Sphere(theta_resolution=8, phi_resolution=8)
    flipped.point_data["Normals"] = -np.asarray(flipped.point_data["Normals"])
    flipped.save(tmp_path / "flipped.vtp")
    with pytest.warns(MeshWarning, match="point against their faces"):
        assert report_of(load_mesh(tmp_path / "flipped.vtp")).flipped_normals == flipped.n_points


@pytest.mark.parametrize(
    "content, name, match",
    [
        (None, "missing.ply", "no such file"),
        ("x", "mesh.xyz", "unknown mesh type"),
        ("garbage", "bad.ply", "bad.ply"),
        ("#VRML V2.0 utf8\nFooBar { }\n", "odd.wrl", "odd.wrl"),
    ],
)
def test_bad_files(tmp_path, content, name, match):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    with pytest.raises((ValueError, FileNotFoundError), match=match):
        load_mesh(path)


def test_point_cloud_and_nan_coordinates(tmp_path):
    pv.PolyData(np.random.default_rng(0).random((10, 3))).save(tmp_path / "cloud.vtp")
    with pytest.raises(ValueError, match="no faces"):
        load_mesh(tmp_path / "cloud.vtp")
    tri = pv.PolyData(np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), np.array([3, 0, 1, 2]))
    tri.save(tmp_path / "nan.vtp")
    with pytest.raises(ValueError, match="NaN or infinite"):
        load_mesh(tmp_path / "nan.vtp")
