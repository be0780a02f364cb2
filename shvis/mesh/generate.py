"""Generated meshes: benchmark blobs, the demo scene and analytic-visibility test scenes.

Everything is built in code (no downloads). Y is up. All meshes come back through
:func:`shvis.mesh.io.prepare_mesh`, i.e. with ``Normals`` and ``part_id`` -- except
:func:`large_torus`, built straight in numpy for memory benchmarks at 10M vertices.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from shvis.mesh.io import prepare_mesh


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


def large_torus(target_vertices: int, ridges: int = 12, rows: int = 256) -> pv.PolyData:
    """A ridged torus of about ``target_vertices`` vertices, built in numpy blocks.

    Major radius 1, tube radius 0.3 swelling and narrowing by 30 % ``ridges`` times
    round the tube's length (the inner side and the narrows are shadowed). Closed and
    periodic, no poles; ``Normals`` from central differences of the grid; points,
    normals and faces built ``rows`` rings at a time; ``part_id`` 0. No VTK filters run
    and VTK takes the face array as it is, so the memory is the mesh's own arrays (24
    bytes a point for the points, the same for the normals, 48 a point for the faces, 8
    for VTK's offsets).
    """
    if target_vertices < 100:
        raise ValueError(f"target_vertices must be >= 100, got {target_vertices}")
    n_u = max(8, int(np.sqrt(target_vertices * 3.0)))  # rings along the tube
    n_v = max(8, target_vertices // n_u)  # points round each ring

    def ring_points(i: np.ndarray) -> np.ndarray:
        u = (i % n_u)[:, None] * (2 * np.pi / n_u)
        v = np.arange(n_v)[None, :] * (2 * np.pi / n_v)
        r = 0.3 * (1.0 + 0.3 * np.cos(ridges * u))
        radial = 1.0 + r * np.cos(v)
        return np.stack([radial * np.cos(u), r * np.sin(v), radial * np.sin(u)], axis=-1).astype(
            np.float64
        )

    points = np.empty((n_u * n_v, 3))
    normals = np.empty((n_u * n_v, 3))
    for start in range(0, n_u, rows):
        i = np.arange(start, min(start + rows, n_u))
        here = ring_points(i)
        du = ring_points(i + 1) - ring_points(i - 1 + n_u)
        dv = np.roll(here, -1, axis=1) - np.roll(here, 1, axis=1)
        n = np.cross(dv, du)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        points[start * n_v : (i[-1] + 1) * n_v] = here.reshape(-1, 3)
        normals[start * n_v : (i[-1] + 1) * n_v] = n.reshape(-1, 3)
    faces = np.empty((2 * n_u * n_v, 3), np.int64)
    j = np.arange(n_v, dtype=np.int64)[None, :]
    for start in range(0, n_u, rows):  # quads of ring i to ring i + 1, a block at a time
        i = np.arange(start, min(start + rows, n_u), dtype=np.int64)[:, None]
        a, b = (i * n_v + j).ravel(), (((i + 1) % n_u) * n_v + j).ravel()
        c, d = (((i + 1) % n_u) * n_v + (j + 1) % n_v).ravel(), (i * n_v + (j + 1) % n_v).ravel()
        block = faces[2 * start * n_v : 2 * (start + len(i)) * n_v]
        block[0::2, 0], block[0::2, 1], block[0::2, 2] = a, c, b  # counter-clockwise seen
        block[1::2, 0], block[1::2, 1], block[1::2, 2] = a, d, c  # from outside
    mesh = pv.PolyData.from_regular_faces(points, faces, deep=False)  # VTK keeps the array
    mesh.point_data["Normals"] = normals
    mesh.point_data["part_id"] = np.zeros(len(points), np.int32)
    return mesh


def ball(radius: float = 0.45, resolution: int = 96) -> pv.PolyData:
    """A UV sphere of ``radius`` about the origin (one part): the dynamic demo's chrome ball."""
    sphere = pv.Sphere(radius=radius, theta_resolution=resolution, phi_resolution=resolution)
    return prepare_mesh(sphere, f"ball r={radius:g}")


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
