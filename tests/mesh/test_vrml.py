"""shvis' VRML 2.0 reader against hand-written files and VTK's own importer."""

import warnings

import numpy as np
import pytest
import pyvista as pv
from scipy.spatial.transform import Rotation

from shvis.mesh import MeshWarning, load_mesh
from shvis.mesh.vrml import read_vrml, transform_matrix
from shvis.mesh.vrml_worker import convert

HEADER = "#VRML V2.0 utf8\n"
QUAD_AND_HEX = """
Shape {
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0,
                               3 0 0, 4 0 0, 4.5 1 0, 4 2 0, 3 2 0, 2.5 1 0 ] }
    coordIndex [ 0 1 2 3 -1, 4 5 6 7 8 9 -1 ]
  }
}
"""


def write(tmp_path, body, name="scene.wrl"):
    path = tmp_path / name
    path.write_text(HEADER + body)
    return path


def test_polygons_fan_into_triangles_with_flat_normals(tmp_path):
    mesh, notes = read_vrml(write(tmp_path, QUAD_AND_HEX))
    assert mesh.n_cells == 2 + 4 and not notes
    assert mesh.area == pytest.approx(1.0 + 3.0)  # unit square + hexagon (2 x 1.5)
    np.testing.assert_allclose(mesh.point_data["Normals"], [[0, 0, 1]] * mesh.n_points)


def test_transform_matrix_follows_the_vrml_order():
    """``T C R SR S SR^-1 C^-1`` composed by hand from scipy rotations, on one point."""
    fields = {
        "translation": np.array([1.0, 2.0, 3.0]),
        "center": np.array([0.5, 0.0, -1.0]),
        "rotation": np.array([0.0, 1.0, 0.0, 0.7]),
        "scaleOrientation": np.array([1.0, 0.0, 0.0, 0.4]),
        "scale": np.array([2.0, 3.0, 0.5]),
    }
    p = np.array([0.3, -0.2, 0.9])
    r = Rotation.from_rotvec([0, 0.7, 0])
    sr = Rotation.from_rotvec([0.4, 0, 0])
    q = p - fields["center"]
    q = sr.apply(sr.inv().apply(q) * fields["scale"])
    q = r.apply(q) + fields["center"] + fields["translation"]
    m = transform_matrix(fields)
    np.testing.assert_allclose(m[:3, :3] @ p + m[:3, 3], q, atol=1e-12)


NESTED = """
DEF XF Transform {
  translation 1 0 0  rotation 0 0 1 1.5707963267948966  scale 2 1 1
  center 0.5 0.5 0  scaleOrientation 0 0 1 0.3
  children [
    Transform { translation 0 0 2 children [
      DEF BOX Shape { geometry IndexedFaceSet {
        coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 ] }
        coordIndex [ 0 3 2 1 -1, 4 5 6 7 -1, 0 1 5 4 -1, 1 2 6 5 -1, 2 3 7 6 -1, 3 0 4 7 -1 ]
      } }
    ] }
  ]
}
Transform { translation 0 10 0 children [ USE BOX ] }
"""


def vrml_transform(p, translation, center, axis_angle, scale, scale_orientation):
    """One point through a VRML Transform, step by step with scipy rotations."""
    r = Rotation.from_rotvec(np.asarray(axis_angle[:3]) * axis_angle[3])
    sr = Rotation.from_rotvec(np.asarray(scale_orientation[:3]) * scale_orientation[3])
    q = np.asarray(p, float) - center
    q = sr.apply(sr.inv().apply(q) * np.asarray(scale))
    return r.apply(q) + center + translation


def test_nested_transforms_and_use_put_every_corner_where_vrml_says(tmp_path):
    ours, notes = read_vrml(write(tmp_path, NESTED))
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    first = vrml_transform(
        corners + [0, 0, 2], [1, 0, 0], [0.5, 0.5, 0], [0, 0, 1, np.pi / 2], [2, 1, 1],
        [0, 0, 1, 0.3],
    )  # fmt: skip
    used = corners + [0, 10, 0]  # USE takes the Shape, not the Transform around it
    part = np.asarray(ours.cell_data["part_id"])
    assert not notes and ours.n_cells == 24 and sorted(np.unique(part)) == [0, 1]
    for label, expected in ((0, first), (1, used)):
        got = ours.extract_cells(np.flatnonzero(part == label)).points
        np.testing.assert_allclose(np.sort(np.unique(np.round(got, 9), axis=0), axis=0),
                                   np.sort(np.unique(np.round(expected, 9), axis=0), axis=0),
                                   atol=1e-7)  # fmt: skip


def test_files_vtk_imports_stay_with_vtk(tmp_path):
    """A plain file goes through VTK's importer: same triangles as its exporter wrote."""
    path = write(tmp_path, QUAD_AND_HEX, "plain.wrl")
    convert(str(path), str(tmp_path / "vtk.vtp"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshWarning)  # no fallback warning
        mesh = load_mesh(path)
    assert mesh.n_cells == pv.read(tmp_path / "vtk.vtp").n_cells == 6


EXTENDED = """
PROTO Wheel [ field SFFloat radius 1 ] { Group { } }
EXTERNPROTO Lamp [ field SFColor tint ] "lamp.wrl#Lamp"
DEF ROOT Transform {
  castleSpecialField 12
  children [
    Wheel { radius 2 }
    Shape {
      appearance Appearance { material Material { diffuseColor 1 0 0 } }
      geometry IndexedFaceSet {
        coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0.5 0.5 1 ] }
        coordIndex [ 0 1 4 -1 1 2 4 -1 2 3 4 -1 3 0 4 -1 ]
        creaseAngle 3.2
        castleShadowCaster TRUE
      }
    }
    Script { eventIn SFFloat set_x field SFInt32 count 3 url "javascript: function f() {}" }
  ]
}
ROUTE ROOT.translation TO ROOT.set_translation
"""


def test_extension_fields_protos_and_creaseangle_through_load_mesh(tmp_path):
    path = write(tmp_path, EXTENDED, "castle.wrl")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    said = " ".join(str(w.message) for w in seen if issubclass(w.category, MeshWarning))
    assert "shvis' VRML reader" in said and "castle.wrl" in said
    assert "Wheel" in said and "castleShadowCaster" in said and "castleSpecialField" in said
    assert mesh.n_cells == 4 and mesh.n_points == 5  # smooth (creaseAngle > pi): shared apex
    apex = np.flatnonzero(np.isclose(mesh.points[:, 2], 1.0))
    np.testing.assert_allclose(mesh.point_data["Normals"][apex], [[0, 0, 1]], atol=1e-9)


def test_normal_index_and_per_face_normals(tmp_path):
    body = """
Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
  coordIndex [ 0 1 2 -1, 0 2 3 -1 ]
  normal Normal { vector [ 0 0 1, 0 1 0 ] }
  normalIndex [ 1 1 1 -1, 0 0 0 -1 ]
} }
Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 5, 1 0 5, 1 1 5 ] }
  coordIndex [ 0 2 1 ]
  ccw FALSE
  normalPerVertex FALSE
  normal Normal { vector [ 1 0 0 ] }
} }
"""
    mesh, _ = read_vrml(write(tmp_path, body))
    part = np.asarray(mesh.cell_data["part_id"])
    normals = np.asarray(mesh.point_data["Normals"])
    faces = np.asarray(mesh.regular_faces)
    np.testing.assert_allclose(normals[faces[0]], [[0, 1, 0]] * 3)
    np.testing.assert_allclose(normals[faces[1]], [[0, 0, 1]] * 3)
    np.testing.assert_allclose(normals[faces[part == 1][0]], [[1, 0, 0]] * 3)
    a, b, c = mesh.points[faces[part == 1][0]]
    assert np.cross(b - a, c - a)[2] > 0  # ccw FALSE turned back to counter-clockwise


def test_crease_angle_splits_a_cube_corner_but_not_a_gentle_fold(tmp_path):
    cube = NESTED.split("DEF BOX ")[1].split("    ] }")[0]
    for crease, expected_points in ((0.5, 24), (2.0, 8)):
        body = cube.replace("coordIndex", f"creaseAngle {crease} coordIndex")
        mesh, _ = read_vrml(write(tmp_path, body))
        assert mesh.n_points == expected_points


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "empty file"),
        ("   \n", "empty file"),
        ("#VRML V1.0 ascii\nSeparator { }\n", "VRML 1.0 is not supported"),
        ("solid x\nendsolid x\n", "no '#VRML V2.0' header"),
        (HEADER + "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 ", "line 2"),
        (HEADER + "Viewpoint { position 0 0 10 }\n", "no IndexedFaceSet"),
        (HEADER + "Transform { children USE NOPE }\n", "undefined 'NOPE'"),
    ],
)
def test_bad_vrml_says_what_and_where(tmp_path, text, match):
    path = tmp_path / "bad.wrl"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as info:
        load_mesh(path)
    assert "bad.wrl" in str(info.value)
