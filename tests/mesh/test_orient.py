"""Meshes the way they come: inside-out shells, two-shell scenes, Z-up files."""

import warnings

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import bake
from shvis.mesh import MeshWarning, load_mesh, prepare_mesh
from shvis.mesh.orient import Z_UP_TO_Y_UP, closed_shells, face_shells, signed_volumes


def reversed_faces(mesh: pv.PolyData) -> pv.PolyData:
    f = np.asarray(mesh.regular_faces)[:, [0, 2, 1]]
    return pv.PolyData(np.asarray(mesh.points), np.hstack([np.full((len(f), 1), 3), f]).ravel())


def sphere():
    s = pv.Sphere(theta_resolution=32, phi_resolution=32).clean().triangulate()
    s.point_data.clear()
    return s


def torus():
    t = pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.35, u_res=48, v_res=24)
    t = t.clean().triangulate()
    t.point_data.clear()  # the source's own normals: shvis computes them from the faces
    return t


def two_shells():
    """A sphere beside a torus with its faces reversed (a one-of-two inside-out scene)."""
    a = sphere().translate((-2.0, 0.0, 0.0))
    b = reversed_faces(torus()).translate((1.5, 0.0, 0.0))
    return a.merge(b).clean()


def prepare(mesh, orient):
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = prepare_mesh(mesh, "test", keep_order=False, orient=orient)
    return out, [str(w.message) for w in seen if issubclass(w.category, MeshWarning)]


def test_shells_closedness_and_signed_volume_oracles():
    s = sphere()
    faces = np.asarray(s.regular_faces)
    labels = face_shells(faces, s.n_points)
    assert labels.max() == 0 and closed_shells(faces, labels).all()
    # the faceted sphere's volume, from VTK's own mass properties
    assert signed_volumes(np.asarray(s.points), faces, labels)[0] == pytest.approx(s.volume)
    rev = np.asarray(reversed_faces(s).regular_faces)
    assert signed_volumes(np.asarray(s.points), rev, labels)[0] == pytest.approx(-s.volume)
    half = s.clip("z")  # an open shell
    hf = np.asarray(half.triangulate().regular_faces)
    assert not closed_shells(hf, face_shells(hf, half.n_points)).any()


@pytest.mark.parametrize("make", [sphere, torus, two_shells])
def test_inside_out_closed_meshes_bake_like_the_right_ones_after_auto(make):
    right = prepare_mesh(make() if make is not two_shells else _two_right(), "ok", keep_order=False)
    inside_out = reversed_faces(make()) if make is not two_shells else make()
    fixed, said = prepare(inside_out, "auto")
    expected_flips = 1 if make is not two_shells else 1  # the torus only, in the scene
    assert any(f"turned {expected_flips} of" in s for s in said), said
    a = bake(right, 2, "shadowed", 64, scheme="fibonacci")
    b = bake(fixed, 2, "shadowed", 64, scheme="fibonacci")
    order = _match(right, fixed)
    np.testing.assert_allclose(fixed["Normals"][order], right["Normals"], atol=1e-9)
    # the rays are twisted by vertex id, and the ids differ: compare to the ray noise
    assert np.abs(b["ao"][order] - a["ao"]).mean() < 0.005
    assert np.abs(b["sh_transfer"][order] - a["sh_transfer"]).mean() < 0.003
    kept, said = prepare(inside_out, "keep")
    assert any("wound inward" in s for s in said)
    ao = bake(kept, 2, "shadowed", 64)["ao"]
    assert (ao < 0.05).sum() > 0.3 * kept.n_points  # today's result: the flipped shell is black


def test_flip_turns_every_shell_and_keep_changes_nothing():
    s = sphere()
    flipped, said = prepare(s, "flip")
    assert "turned all 1 shells over" in said[-1]
    np.testing.assert_allclose(
        flipped["Normals"], -prepare_mesh(s, "x", keep_order=False)["Normals"], atol=1e-12
    )
    with pytest.raises(ValueError, match="orient must be one of auto, keep, flip"):
        prepare_mesh(s, "x", orient="sideways")


def test_normals_are_the_active_normals():
    mesh = prepare_mesh(sphere(), "x", keep_order=False)
    assert mesh.point_data.active_normals_name == "Normals"


def test_a_z_up_file_loads_like_the_same_mesh_stored_y_up(tmp_path):
    y_up = torus()  # the ring lies in the XY plane: stored "Z-up", it stands up in Y-up
    stored = y_up.copy()
    stored.points = np.asarray(y_up.points) @ Z_UP_TO_Y_UP  # the inverse of the load's turn
    stored.save(tmp_path / "ring.ply")
    y_up.save(tmp_path / "ring-y.ply")  # the same float32 file format for the reference
    loaded = load_mesh(tmp_path / "ring.ply", up="z")
    reference = load_mesh(tmp_path / "ring-y.ply")
    np.testing.assert_allclose(loaded.points, reference.points, atol=1e-5)
    np.testing.assert_allclose(loaded["Normals"], reference["Normals"], atol=1e-5)
    plain = load_mesh(tmp_path / "ring.ply")
    assert np.ptp(plain.points[:, 1]) < 1.0 < np.ptp(loaded.points[:, 1])  # lying vs standing


def _two_right():
    return sphere().translate((-2.0, 0.0, 0.0)).merge(torus().translate((1.5, 0.0, 0.0))).clean()


def _match(a, b):
    """Index into b of each vertex of a (the same points, maybe in another order)."""
    from scipy.spatial import cKDTree

    dist, idx = cKDTree(np.asarray(b.points)).query(np.asarray(a.points))
    assert dist.max() < 1e-6
    return idx


def bowl():
    """An open hemispherical bowl (opening up), wound outward like pv.Sphere."""
    b = pv.Sphere(theta_resolution=40, phi_resolution=40, end_phi=100).clean().triangulate()
    b.point_data.clear()
    return b


def test_inside_out_open_bowl_is_turned_and_its_ao_matches_the_right_one():
    right, said_right = prepare(bowl(), "auto")
    fixed, said = prepare(reversed_faces(bowl()), "auto")
    assert not said_right
    assert any("1 of 1 open shells" in s for s in said)
    np.testing.assert_allclose(fixed.point_data["Normals"], right.point_data["Normals"], atol=1e-9)
    kept, said_keep = prepare(reversed_faces(bowl()), "keep")
    assert any("wound inward" in s for s in said_keep)
    ao = {k: bake(m, 1, "shadowed", 64)["ao"].mean() for k, m in [("r", right), ("k", kept)]}
    # outward normals: the outside sees the sky; kept inside-out, the AO rays start inward
    assert ao["r"] > ao["k"] + 0.1


def test_sheets_facing_each_other_are_kept():
    """A disc over a floor and a lone plane tie in the outside test: nothing is turned."""
    floor = pv.Plane(direction=(0, 1, 0), i_resolution=4, j_resolution=4).triangulate()
    disc = pv.Disc(center=(0, 0.5, 0), outer=0.3, normal=(0, -1, 0), c_res=24).triangulate()
    for scene in (floor, floor.merge(disc, merge_points=False), reversed_faces(floor)):
        mesh = pv.PolyData(scene.points, scene.faces)
        _, said = prepare(mesh, "auto")
        assert not any("right side out" in s for s in said), said


def test_warn_false_keeps_the_warning_on_the_mesh_only(tmp_path):
    from shvis.mesh.io import warnings_of

    reversed_faces(sphere()).save(tmp_path / "inside_out.ply")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        quiet = load_mesh(tmp_path / "inside_out.ply", warn=False)
    assert not [w for w in seen if issubclass(w.category, MeshWarning)]
    (line,) = warnings_of(quiet)
    assert "inside_out.ply" in line and "right side out" in line
    with pytest.warns(MeshWarning, match="right side out"):
        loud = load_mesh(tmp_path / "inside_out.ply")
    assert warnings_of(loud) == [line]
