"""Two-sided sheets stored as two back-to-back copies draw the side that faces the eye.

The oracle of the picture: seen from above, a sheet lit from above shows its upper side
only -- a uniform bright surface with no pixel of the dark underside among it (the
z-fighting of two coincident, differently triangulated copies made a salt-and-pepper of
both). The geometric oracle: after loading, each side lies in front of the other along
its own normal.
"""

from __future__ import annotations

import warnings

import numpy as np
import pyvista as pv

from shvis.bake import bake
from shvis.lighting import synthetic as S
from shvis.mesh import MeshWarning, prepare_mesh
from shvis.mesh.twin_sheets import TWIN_GAP, separate_twin_sheets, twin_vertices
from shvis.render.offscreen import offscreen_plotter
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh.euler import axis_rotation

N = 24  # quads along each side of the sheet


#: The sheet's tilt (a plane along no axis: its depths are rounded differently per copy).
TILT = axis_rotation("z", np.radians(23.0)) @ axis_rotation("x", np.radians(31.0))


def sheet_copies() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A square sheet twice, tilted by :data:`TILT`: the copy facing ``TILT @ +y`` first,
    then the copy facing away (drawn last: it wins the depth test's ties), each split
    along its own diagonals.

    Returns points, faces and each face's part (0: the front copy, 1: the back copy); the
    copies have their own vertices at the same positions, as CAD exports write them.
    """
    u = np.linspace(-1.0, 1.0, N + 1)
    x, z = np.meshgrid(u, u, indexing="ij")
    grid = np.stack([x.ravel(), np.zeros(x.size), z.ravel()], axis=1) @ TILT.T
    idx = np.arange(grid.shape[0]).reshape(N + 1, N + 1)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    # front copy: normal +y, quads split a-c; back copy: normal -y, split b-d
    front = np.concatenate([np.stack([a, d, c], 1), np.stack([a, c, b], 1)])
    back = np.concatenate([np.stack([a, b, d], 1), np.stack([b, c, d], 1)]) + len(grid)
    points = np.concatenate([grid, grid])
    faces = np.concatenate([front, back])
    parts = np.repeat([0, 1], [len(front), len(back)])
    return points, faces, parts


def loaded_sheet(copies: tuple[int, ...] = (0, 1)) -> tuple[pv.PolyData, list[str]]:
    """The sheet's ``copies`` (0: front, 1: back) as :func:`prepare_mesh` loads them."""
    points, faces, parts = sheet_copies()
    keep = np.isin(parts, copies)
    used, inverse = np.unique(faces[keep], return_inverse=True)
    faces = inverse.reshape(-1, 3)
    mesh = pv.PolyData(points[used], np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    mesh.cell_data["part_id"] = parts[keep].astype(np.int32)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = prepare_mesh(mesh, "sheet.obj", keep_order=False)
    return out, [str(w.message) for w in seen if issubclass(w.category, MeshWarning)]


def test_back_to_back_copies_are_found_and_only_they():
    points, _, _ = sheet_copies()
    up = TILT[:, 1]  # the front copy's normal; its vertices come first
    normals = np.concatenate(
        [np.tile(up, (len(points) // 2, 1)), np.tile(-up, (len(points) // 2, 1))]
    )
    assert twin_vertices(points, normals).all()
    sphere = pv.Sphere(theta_resolution=16, phi_resolution=12).triangulate().clean()
    s_points = np.asarray(sphere.points, dtype=np.float64)
    s_normals = np.asarray(sphere.compute_normals().point_data["Normals"], dtype=np.float64)
    assert not twin_vertices(s_points, s_normals).any()
    # the same surface twice facing the *same* way is a duplicate, not a two-sided sheet
    doubled = np.concatenate([s_points, s_points])
    assert not twin_vertices(doubled, np.concatenate([s_normals, s_normals])).any()
    same, found = separate_twin_sheets(s_points, s_normals)
    assert same is s_points and found.vertices == 0 and not found.warnings()


def test_each_side_lies_in_front_of_the_other_along_its_normal_and_the_load_says_so():
    mesh, messages = loaded_sheet()
    assert any("back-to-back twins" in m for m in messages), messages
    height = np.asarray(mesh.points) @ TILT[:, 1]  # along the front copy's normal
    normals = np.asarray(mesh.point_data["Normals"]) @ TILT[:, 1]
    part = np.asarray(mesh.point_data["part_id"])
    diag = float(np.linalg.norm(np.ptp(np.asarray(mesh.points), axis=0)))
    front, back = part == 0, part == 1
    assert np.all(normals[front] > 0.99) and np.all(normals[back] < -0.99)
    assert np.allclose(height[front], TWIN_GAP * diag, rtol=1e-3, atol=0)
    assert np.allclose(height[back], -TWIN_GAP * diag, rtol=1e-3, atol=0)


def picture_from_the_front(mesh: pv.PolyData) -> np.ndarray:
    """The sheet under a sky bright on its front side and black behind, seen from the front.

    Grey levels 0-255 (H, W).
    """
    baked = bake(mesh, 2, "unshadowed", 16)
    up = TILT[:, 1]
    sky = S.gradient((1.0, 1.0, 1.0), (0.5, 0.5, 0.5), (0.02, 0.02, 0.02), up=tuple(up))
    plotter = offscreen_plotter((320, 320))
    try:
        plotter.set_background("black")
        add_sh_mesh(plotter, baked, sky.to_environment(128).project(2), lmax=2)
        plotter.camera.position = tuple(4.0 * up)
        plotter.camera.focal_point = (0.0, 0.0, 0.0)
        plotter.camera.up = tuple(TILT[:, 2])
        plotter.reset_camera_clipping_range()
        image = np.asarray(plotter.screenshot(return_img=True), dtype=np.float64)
    finally:
        plotter.close()
    return image.mean(axis=2)


def test_seen_from_the_front_the_sheet_shows_its_front_side_only():
    """The two copies' picture equals the front copy's alone (the back one, drawn last and
    winning the depth test's ties, showed instead: 108 grey levels for 180)."""
    both = picture_from_the_front(loaded_sheet((0, 1))[0])[120:200, 120:200]  # inside
    front = picture_from_the_front(loaded_sheet((0,))[0])[120:200, 120:200]
    assert np.median(front) > 100, np.median(front)  # lit by the bright half of the sky
    difference = np.abs(both - front)
    assert difference.mean() <= 1.0 and np.mean(difference > 8) < 0.001, (
        difference.mean(), np.mean(difference > 8))  # fmt: skip


def test_openfoams_motorbike_fairing_is_drawn_without_speckles(tmp_path):
    """OpenFOAM's motorbike (Debian's openfoam-examples; its fairing, mud guard, radiator
    and frame are two-sided sheets stored as back-to-back copies), rendered by the CLI as a
    user would: ``shvis render motorbike.obj --up z --mode ao``. Salt and pepper, by the
    image's own measure: pixels more than 60 grey levels off the median of their 3 x 3
    neighbourhood. Before the twins were parted 3.1 % of the bike's pixels were, after
    0.11 %; held at 0.5 %."""
    import subprocess
    import sys

    from PIL import Image
    from scipy.ndimage import median_filter

    from shvis.bench.meshes import public_mesh

    out = tmp_path / "bike.png"
    done = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "render", str(public_mesh("openfoam-motorbike")),
         "--up", "z", "--mode", "ao", "--rays", "64", "--lmax", "2", "--view", "-x",
         "--size", "900x600", "-o", str(out)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "back-to-back twins" in done.stderr
    grey = np.asarray(Image.open(out).convert("L"), dtype=np.float64)
    bike = np.abs(grey - grey[0, 0]) > 3  # not the plain background
    assert bike.mean() > 0.1
    speckled = bike & (np.abs(grey - median_filter(grey, size=3)) > 60)
    assert speckled.sum() / bike.sum() < 0.005, speckled.sum() / bike.sum()
