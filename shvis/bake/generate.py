"""Generated meshes: benchmark blobs, the demo scene and analytic-visibility test scenes.

Everything is built in code (no downloads). Y is up. All meshes come back through
:func:`shvis.bake.mesh_io.prepare_mesh`, i.e. with ``Normals`` and ``part_id``.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.bake.mesh_io import prepare_mesh


def blob(
    target_vertices: int = 40_000, seed: int = 0, cavities: int = 6, radius: float = 1.0
) -> pv.PolyData:
    """A displaced sphere with smooth bumps and deep dents (cavities): about N vertices.

    Built on a UV sphere of ``sqrt(N)`` x ``sqrt(N)`` resolution; the displacement is a sum
    of Gaussian bumps (+) and cavities (-) in the angle from random centres.
    """
    if target_vertices < 100:
        raise ValueError(f"target_vertices must be >= 100, got {target_vertices}")
    res = int(np.sqrt(target_vertices))
    sphere = pv.Sphere(radius=1.0, theta_resolution=res, phi_resolution=res + 2)
    pts = np.asarray(sphere.points, dtype=np.float64)
    dirs = pts / np.linalg.norm(pts, axis=1)[:, None]
    rng = np.random.default_rng(seed)
    r = np.ones(len(dirs))
    for k in range(12 + cavities):
        centre = rng.normal(size=3)
        centre /= np.linalg.norm(centre)
        angle = np.arccos(np.clip(dirs @ centre, -1, 1))
        if k < 12:
            r += rng.uniform(0.03, 0.12) * np.exp(-((angle / rng.uniform(0.3, 0.7)) ** 2))
        else:
            r -= rng.uniform(0.25, 0.4) * np.exp(-((angle / rng.uniform(0.12, 0.22)) ** 2))
    sphere.points = radius * dirs * r[:, None]
    return prepare_mesh(sphere.clean(), f"blob {target_vertices} seed {seed}", keep_order=False)


def ground_plane(size: float = 6.0, resolution: int = 60, height: float = 0.0) -> pv.PolyData:
    """A square ``size`` x ``size`` in the plane ``y = height``, normal +Y."""
    plane = pv.Plane(
        center=(0, height, 0),
        direction=(0, 1, 0),
        i_size=size,
        j_size=size,
        i_resolution=resolution,
        j_resolution=resolution,
    )
    return prepare_mesh(plane, "ground plane")


def demo_scene(target_vertices: int = 30_000) -> pv.PolyData:
    """The built-in scene: a cavity blob resting on a ground plane (two parts)."""
    body = blob(target_vertices, seed=3)
    lowest = float(body.points[:, 1].min())
    ground = ground_plane(size=5.0, resolution=50, height=lowest - 0.02)
    body.cell_data["part_id"][:] = 0
    ground.cell_data["part_id"][:] = 1
    merged = body.merge(ground, merge_points=False)
    merged = pv.PolyData(merged.points, merged.faces)  # drop stale arrays; re-derive below
    merged.cell_data["part_id"] = np.concatenate(
        [np.zeros(body.n_cells, int), np.ones(ground.n_cells, int)]
    )
    return prepare_mesh(merged, "demo scene", keep_order=False)


def wall_scene(
    distance: float = 1.0, extent: float = 2000.0, resolution: int = 4
) -> tuple[pv.PolyData, int]:
    """A floor (y = 0) with a wall ``x = distance`` rising from it; returns (mesh, vertex).

    The wall is ``extent`` high and wide: from the returned floor vertex (at the origin) it
    hides, up to O(distance / extent), every direction with ``w_x > 0`` -- AO 1/2, and the
    bent normal tilts away from the wall by ``atan(2 / pi)`` = 32.48 degrees.
    """
    floor = pv.Plane(
        center=(0, 0, 0),
        direction=(0, 1, 0),
        i_size=4 * distance,
        j_size=4 * distance,
        i_resolution=resolution,
        j_resolution=resolution,
    )
    wall = pv.Plane(
        center=(distance, extent / 2, 0),
        direction=(-1, 0, 0),
        i_size=extent,
        j_size=2 * extent,
        i_resolution=2,
        j_resolution=2,
    )
    mesh = _parts(floor, wall, "wall scene")
    return mesh, _nearest(mesh, (0.0, 0.0, 0.0))


def bowl_scene(radius: float = 1.0, resolution: int = 120) -> tuple[pv.PolyData, int]:
    """An open hemispherical bowl, centre (0, R, 0); returns (mesh, bottom vertex).

    Inward normals. From the bottom the rim subtends a 45 degree cone: AO = sin^2 45 = 1/2.
    """
    sphere = pv.Sphere(
        radius=radius,
        center=(0, radius, 0),
        direction=(0, 1, 0),
        theta_resolution=resolution,
        phi_resolution=resolution,
        start_phi=90,
        end_phi=180,
    )
    mesh = prepare_mesh(sphere, "bowl", keep_order=False)
    inward = np.array([0.0, radius, 0.0]) - np.asarray(mesh.points)
    mesh.point_data["Normals"] = inward / np.linalg.norm(inward, axis=1)[:, None]
    return mesh, _nearest(mesh, (0.0, 0.0, 0.0))


def disc_scene(
    half_angle_deg: float = 45.0, height: float = 1.0, resolution: int = 96
) -> tuple[pv.PolyData, int]:
    """A plane with a disc of half-angle ``a`` (seen from the origin) above it.

    AO at the origin vertex is ``cos^2 a`` (1/2 for 45 degrees).
    """
    r = height * np.tan(np.radians(half_angle_deg))
    plane = pv.Plane(
        center=(0, 0, 0),
        direction=(0, 1, 0),
        i_size=4 * height,
        j_size=4 * height,
        i_resolution=4,
        j_resolution=4,
    )
    disc = pv.Disc(
        center=(0, height, 0), inner=0.0, outer=r, normal=(0, -1, 0), r_res=8, c_res=resolution
    )
    mesh = _parts(plane, disc, "disc scene")
    return mesh, _nearest(mesh, (0.0, 0.0, 0.0))


def _parts(first: pv.PolyData, second: pv.PolyData, name: str) -> pv.PolyData:
    a, b = first.triangulate(), second.triangulate()
    merged = a.merge(b, merge_points=False)
    merged = pv.PolyData(merged.points, merged.faces)
    merged.cell_data["part_id"] = np.concatenate(
        [np.zeros(a.n_cells, int), np.ones(b.n_cells, int)]
    )
    return prepare_mesh(merged, name, keep_order=False)


def _nearest(mesh: pv.PolyData, point) -> int:
    return int(np.argmin(np.linalg.norm(np.asarray(mesh.points) - np.asarray(point), axis=1)))
