"""Orientation on files as CAD and CFD tools write them: triangle soups, one solid per
patch, ``ccw FALSE`` and ``solid FALSE`` VRML.

Oracle throughout: on a convex closed shell an outward normal satisfies
``n . (p - centre) > 0`` at every vertex (the centre: the shell's vertex mean).
"""

import warnings

import numpy as np
import pyvista as pv

from shvis.mesh import MeshWarning, load_mesh, prepare_mesh


def sphere_arrays(centre=(0.0, 0.0, 0.0), radius=1.0):
    s = pv.Sphere(radius=radius, center=centre, theta_resolution=24, phi_resolution=16)
    s = s.clean().triangulate()
    return np.asarray(s.points, dtype=np.float64), np.asarray(s.regular_faces, dtype=np.int64)


def soup(points, faces):
    """Every face with its own three corners, as STL and many CAD exports store them."""
    return points[faces.reshape(-1)], np.arange(faces.size).reshape(-1, 3)


def polydata(points, faces, parts=None):
    mesh = pv.PolyData(points, np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    if parts is not None:
        mesh.cell_data["part_id"] = np.asarray(parts, dtype=np.int32)
    return mesh


def outward(mesh) -> np.ndarray:
    """Per vertex used by a face: its normal points away from the vertices' mean."""
    used = np.unique(np.asarray(mesh.regular_faces))
    p = np.asarray(mesh.points)[used]
    n = np.asarray(mesh.point_data["Normals"])[used]
    return np.einsum("ij,ij->i", n, p - p.mean(axis=0)) > 0


def face_outward(mesh, cells) -> np.ndarray:
    """Per chosen cell: its winding normal points away from their vertex mean."""
    faces = np.asarray(mesh.regular_faces)[cells]
    p = np.asarray(mesh.points)
    a, b, c = (p[faces[:, k]] for k in range(3))
    centre = p[np.unique(faces)].mean(axis=0)
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), (a + b + c) / 3 - centre) > 0


def prepare(mesh, orient="auto"):
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = prepare_mesh(mesh, "robot.stl", keep_order=False, orient=orient)
    return out, [str(w.message) for w in seen if issubclass(w.category, MeshWarning)]


def test_an_inside_out_triangle_soup_is_welded_turned_and_named():
    points, faces = soup(*sphere_arrays())
    fixed, said = prepare(polydata(points, faces[:, [0, 2, 1]]))
    assert outward(fixed).all()
    assert len(said) == 1 and "robot.stl" in said[0] and "right side out" in said[0]
    assert "part 0" in said[0]
    right, said_right = prepare(polydata(points, faces))
    assert outward(right).all() and not said_right


def test_open_soups_are_not_turned():
    """A plane and an outward half sphere, as soups: auto leaves them as keep does."""
    plane = pv.Plane(i_resolution=6, j_resolution=6).triangulate()
    half = pv.Sphere(theta_resolution=24, phi_resolution=16, end_phi=90).clean().triangulate()
    for surface in (plane, half):
        points, faces = soup(np.asarray(surface.points), np.asarray(surface.regular_faces))
        auto, said = prepare(polydata(points, faces))
        kept, _ = prepare(polydata(points, faces), "keep")
        assert not any("right side out" in s for s in said), said
        np.testing.assert_array_equal(auto.regular_faces, kept.regular_faces)


def test_of_two_shells_in_one_solid_only_the_inverted_one_turns():
    left, left_faces = soup(*sphere_arrays((-2.0, 0.0, 0.0)))
    right, right_faces = soup(*sphere_arrays((2.0, 0.0, 0.0)))
    points = np.vstack([left, right])
    faces = np.vstack([left_faces, right_faces[:, [0, 2, 1]] + len(left)])
    fixed, said = prepare(polydata(points, faces))
    n = len(left_faces)
    assert face_outward(fixed, np.arange(n)).all()
    assert face_outward(fixed, np.arange(n, 2 * n)).all()
    np.testing.assert_array_equal(fixed.regular_faces[:n], left_faces)  # untouched
    assert any("turned 1 of 2 closed shells" in s for s in said), said


def patched_sphere():
    """A sphere stored as four open patches (one part each, by the sign of x and z)."""
    points, faces = sphere_arrays()
    centre = points[faces].mean(axis=1)
    parts = (centre[:, 0] > 0).astype(int) + 2 * (centre[:, 2] > 0)
    return points, faces, parts


def test_patches_of_a_closed_surface_wound_inward_are_turned_each():
    points, faces, parts = patched_sphere()
    inverted = np.isin(parts, [1, 2])  # two of the four patches inside out
    wound = np.where(inverted[:, None], faces[:, [0, 2, 1]], faces)
    fixed, said = prepare(polydata(points, wound, parts))
    assert face_outward(fixed, np.arange(len(faces))).all()
    assert any("2 of 4 open shells" in s and "parts 1, 2" in s for s in said), said
    every, said_every = prepare(polydata(points, faces[:, [0, 2, 1]], parts))
    assert face_outward(every, np.arange(len(faces))).all()
    assert any("4 of 4 open shells" in s for s in said_every), said_every


def test_a_multi_solid_stl_wound_inward_loads_outward(tmp_path):
    """The CFD case: one ASCII STL solid per patch, every facet wound inward."""
    points, faces, parts = patched_sphere()
    lines = []
    for part in range(4):
        lines.append(f"solid patch{part}")
        for face in faces[parts == part][:, [0, 2, 1]]:
            lines += ["facet normal 0 0 0", "outer loop"]
            lines += [f"vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in points[face]]
            lines += ["endloop", "endfacet"]
        lines.append(f"endsolid patch{part}")
    path = tmp_path / "car.stl"
    path.write_text("\n".join(lines) + "\n")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    said = [str(w.message) for w in seen if issubclass(w.category, MeshWarning)]
    assert outward(mesh).all()
    assert any("car.stl" in s and "right side out" in s for s in said), said


def test_a_shell_enclosed_by_another_is_named_as_doubtful():
    outer, outer_faces = sphere_arrays(radius=2.0)
    inner, inner_faces = sphere_arrays(radius=0.5)
    points = np.vstack([outer, inner])
    faces = np.vstack([outer_faces, inner_faces + len(outer)])
    parts = np.repeat([0, 1], [len(outer_faces), len(inner_faces)])
    fixed, said = prepare(polydata(points, faces, parts))
    kept, _ = prepare(polydata(points, faces, parts), "keep")
    np.testing.assert_array_equal(fixed.regular_faces, kept.regular_faces)
    assert any("part 1:" in s and "blocked" in s for s in said), said
    assert not any("part 0:" in s for s in said)


def vrml(points, faces, fields=""):
    """One IndexedFaceSet Shape as VRML 2.0 text (``fields``: ccw, solid, ...)."""
    point = ", ".join(" ".join(f"{v:.9g}" for v in p) for p in points)
    index = ", ".join(" ".join(str(i) for i in f) + " -1" for f in faces)
    return (
        "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { "
        f"{fields} coord Coordinate {{ point [ {point} ] }} coordIndex [ {index} ] }} }}\n"
    )


def load(path, orient):
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        mesh = load_mesh(path, orient=orient)
    return mesh, [str(w.message) for w in seen if issubclass(w.category, MeshWarning)]


def test_ccw_false_vrml_loads_with_the_normals_the_file_means(tmp_path):
    """The same sphere, ccw TRUE and (index order reversed) ccw FALSE, welded and as a soup:
    with ``--orient keep`` -- the reader alone -- both come out outward."""
    for points, faces in (sphere_arrays(), soup(*sphere_arrays())):
        (tmp_path / "ccw.wrl").write_text(vrml(points, faces, "ccw TRUE"))
        (tmp_path / "cw.wrl").write_text(vrml(points, faces[:, ::-1], "ccw FALSE"))
        ccw, _ = load(tmp_path / "ccw.wrl", "keep")
        cw, said = load(tmp_path / "cw.wrl", "keep")
        assert outward(ccw).all() and outward(cw).all()
        assert face_outward(cw, np.arange(cw.n_cells)).all()
        assert any("cw.wrl" in s and "ccw FALSE" in s for s in said), said
        assert not any("wound inward" in s for s in said), said


def test_solid_false_is_noted_and_its_winding_made_consistent(tmp_path):
    """A two-sided (solid FALSE) closed sphere with every other face wound backwards."""
    points, faces = sphere_arrays()
    scrambled = faces.copy()
    scrambled[::2] = scrambled[::2, ::-1]
    (tmp_path / "shell.wrl").write_text(vrml(points, scrambled, "solid FALSE"))
    mesh, said = load(tmp_path / "shell.wrl", "auto")
    assert np.asarray(mesh.cell_data["two_sided"]).all()
    assert face_outward(mesh, np.arange(mesh.n_cells)).all()
    assert any("shell.wrl" in s and "two-sided (solid FALSE)" in s for s in said), said
    kept, said_kept = load(tmp_path / "shell.wrl", "keep")
    assert not face_outward(kept, np.arange(kept.n_cells)).all()
    assert any("not trusted" in s for s in said_kept), said_kept
