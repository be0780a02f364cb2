"""Embree's fast mode for the bake's hemisphere rays, its robust mode for everything else.

Oracle: a float64 Moller-Trumbore ray-triangle test over every triangle, in numpy.
"""

import numpy as np
import pyvista as pv

from shvis.bake.light_visibility import light_visibility
from shvis.bake.ray_plan import RayPlan, hemisphere_scene
from shvis.bake.settings import BakeSettings
from shvis.lighting import DirectionalLight
from shvis.mesh import generate as G
from shvis.mesh.rays import RayScene


def brute_force_blocked(points, faces, origins, dirs, margin=1e-7):
    """(blocked, ambiguous) per ray: a hit with t > 0 on any triangle, in float64.

    ``ambiguous``: the ray passes within ``margin`` (barycentric) of some triangle's edge,
    where float32 tracers may rightly answer either way.
    """
    tri = np.asarray(points, np.float64)[np.asarray(faces)]
    v0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    blocked = np.zeros(len(origins), bool)
    ambiguous = np.zeros(len(origins), bool)
    for s in range(0, len(origins), 1024):
        o = np.asarray(origins[s : s + 1024], np.float64)[:, None, :]
        d = np.asarray(dirs[s : s + 1024], np.float64)[:, None, :]
        p = np.cross(d, e2)
        det = np.einsum("rtk,tk->rt", p, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            tvec = o - v0
            u = np.einsum("rtk,rtk->rt", tvec, p) * inv
            q = np.cross(tvec, e1)
            v = np.einsum("rtk,rtk->rt", d, q) * inv
            t = np.einsum("tk,rtk->rt", e2, q) * inv
        w = 1.0 - u - v
        inside = (u >= 0) & (v >= 0) & (w >= 0) & (t > 0) & np.isfinite(t)
        near_edge = (np.minimum(np.minimum(np.abs(u), np.abs(v)), np.abs(w)) < margin) & (t > 0)
        blocked[s : s + 1024] = inside.any(axis=1)
        ambiguous[s : s + 1024] = near_edge.any(axis=1)
    return blocked, ambiguous


def aligned_grids(shift=(0.03, 0.07), height=0.5) -> pv.PolyData:
    """A 20 x 20 ground grid and, above it, a 10 x 10 plate of the same spacing, shifted."""
    ground = pv.Plane(direction=(0, 0, 1), i_size=2, j_size=2, i_resolution=20, j_resolution=20)
    plate = pv.Plane(
        center=(*shift, height), direction=(0, 0, -1), i_size=1, j_size=1,
        i_resolution=10, j_resolution=10,
    )  # fmt: skip
    return (
        ground.triangulate()
        .merge(plate.triangulate())
        .compute_normals(cell_normals=False, split_vertices=False, auto_orient_normals=False)
    )


def bake_rays(mesh: pv.PolyData, rays: int = 32):
    """Every vertex's hemisphere rays as the bake casts them: (origins, dirs), (M, 3)."""
    plan = RayPlan.of_mesh(mesh, BakeSettings(lmax=2, mode="shadowed", rays=rays))
    origins, dirs = [], []
    for start in plan.starts():
        _, at, d = plan.rays(start)
        origins.append(plan.ray_origins(at))
        dirs.append(d.reshape(-1, 3))
    return np.concatenate(origins), np.concatenate(dirs)


def test_the_fast_mode_answers_the_bakes_rays_as_a_brute_force_tracer():
    for mesh in (G.blob(300, seed=1), aligned_grids()):
        points, faces = np.asarray(mesh.points), np.asarray(mesh.regular_faces)
        origins, dirs = bake_rays(mesh)
        expected, ambiguous = brute_force_blocked(points, faces, origins, dirs)
        scene = hemisphere_scene(points, faces)
        try:
            blocked = scene.occluded(origins, dirs)
        finally:
            scene.close()
        assert ambiguous.mean() < 1e-3  # the bake's rays meet edges at no special place
        np.testing.assert_array_equal(blocked[~ambiguous], expected[~ambiguous])
        assert 0.01 < expected.mean() < 0.99  # the scene does block some rays


def test_parallel_rays_through_the_vertices_of_aligned_grids_need_the_robust_mode():
    """Where the fast mode is known to fail, and the lights (robust) do not."""
    shift, height = (0.03, 0.07), 0.5
    mesh = aligned_grids(shift, height)
    towards = np.array([*shift, height]) / np.linalg.norm([*shift, height])
    points = np.asarray(mesh.points)
    ground = (np.abs(points[:, 2]) < 1e-12) & np.all(np.abs(points[:, :2]) < 0.45, axis=1)
    # every ray from a ground vertex along ``towards`` runs through a vertex of the plate
    origins = points[ground] + 1e-6 * towards
    dirs = np.tile(towards, (len(origins), 1))
    leaked = {}
    for robust in (True, False):
        scene = RayScene(points, np.asarray(mesh.regular_faces), robust=robust)
        try:
            leaked[robust] = int(np.count_nonzero(~scene.occluded(origins, dirs)))
        finally:
            scene.close()
    assert leaked[False] > 0, "the fast mode no longer leaks here: revisit the docstrings"
    assert leaked[True] == 0
    # a point-like light along ``towards``; origins lifted along these normals stay lined up
    mesh.point_data["Normals"] = np.tile(towards, (mesh.n_points, 1))
    sun = DirectionalLight(towards, 0.0, np.ones(3))
    visible = light_visibility(mesh, [sun], samples=1, vertices=np.flatnonzero(ground))
    np.testing.assert_array_equal(visible[:, 0], 0.0)
