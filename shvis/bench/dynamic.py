"""``shvis bench dynamic``: how wrong each near-light method is, against distance.

A cavity blob (bounding radius ``R``), baked shadowed at lmax 6, lit by one spherical
emitter of radius ``R / 4`` whose centre sits at distance ``d`` from the blob's origin
(direction (1, 1, 0.5)), ``d / R`` from 1.5 to 20. On 300 vertices the irradiance
``pi T . L_v`` of each method (:mod:`shvis.lighting.local`) -- the single point at the
origin, the thesis' distance weighting (strength 1), radiance sampling with K = 4
(a tetrahedron) and K = 8 (the corners of a cube) sample points at half the bounding
radius -- against the SH-free per-vertex reference with visibility
(:func:`shvis.accuracy.reference_irradiance` with ``lights``): error = mean ``|E - E_ref|``
over the mean ``E_ref``, the reference's noise taken out. That error also holds the SH
band limit's (a small bright source rings at any lmax: the issue the extracted lights
solve), so each method is also compared with **per-vertex SH** -- the emitter's exact cap
coefficients at every vertex, the best any SH method can do -- which isolates the
near-field approximation the methods make. Also timed: each method's
per-frame work when the light moves (the SH of the emitter at the points; per-vertex
weights), scaled to 200k vertices.

**Neighbours** (:mod:`shvis.render.neighbourhood`): the per-frame cost of every object's
cube map -- ray-cast over the other objects and the lamp, projected, the uniforms set on
each SH actor -- for 1 to 4 blobs (30k vertices each, lmax 4, in a row) at 8^2, 16^2 and
32^2 faces (min / median / max of 7 updates); and what the face size costs in accuracy: a
black sphere at ``d / r = 2`` beside a small sphere under a uniform sky, the irradiance of
the side facing it against the closed form ``pi L (1 - (r/d)^2)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shvis.accuracy.error import relative_error
from shvis.accuracy.reference import reference_irradiance
from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.bench.common import best_time, new_figure, save_figure, time_stats, write_json
from shvis.lighting.environment import Environment
from shvis.lighting.local import SphereLight, distance_weights, sampled_sh
from shvis.mesh import generate as G
from shvis.sh import clamped_cosine_zh, n_coeffs, rotate_zonal
from shvis.shading.neighbours import Body, local_environment

LMAX = 6
RATIOS = (1.5, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0)
DIRECTION = np.array([1.0, 1.0, 0.5]) / np.linalg.norm([1.0, 1.0, 0.5])
TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) / np.sqrt(3)


def methods(light, points, origin, samples4, samples8):
    """Per-vertex SH light (V, n, 3) or (n, 3) with per-vertex weights, per method."""
    at_origin = light.sh_at(origin[None], LMAX)[0]
    return {
        "per-vertex SH": (light.sh_at(points, LMAX), None),
        "single point": (at_origin, None),
        "distance weighting": (at_origin, distance_weights(light, points, origin)),
        "radiance sampling K=4": (sampled_sh(light, points, samples4, LMAX), None),
        "radiance sampling K=8": (sampled_sh(light, points, samples8, LMAX), None),
    }


def estimate(transfer, sh, weights) -> np.ndarray:
    """``pi T . L`` (V, 3) for one light (n, 3) with optional weights, or per-vertex SH."""
    if sh.ndim == 3:
        return np.pi * np.einsum("vn,vnc->vc", transfer, sh)
    out = np.pi * transfer @ sh
    return out if weights is None else out * weights[:, None]


def measure(quick: bool) -> dict:
    """Errors per method and distance, and the per-frame costs."""
    mesh = G.blob(8000 if quick else 30_000, seed=5)
    points = np.asarray(mesh.points, dtype=np.float64)
    origin = points.mean(axis=0)
    radius = float(np.linalg.norm(points - origin, axis=1).max())
    baked = bake(mesh, LMAX, "shadowed", 128 if quick else 512)
    rng = np.random.default_rng(0)
    ids = np.sort(rng.choice(mesh.n_points, 100 if quick else 300, replace=False))
    transfer = np.asarray(BakedMesh.from_polydata(baked).transfer, np.float64)[ids]
    black = Environment.from_array(np.zeros((32, 64, 3)), "latlong")
    samples4, samples8 = origin + 0.5 * radius * TETRAHEDRON, origin + 0.5 * radius * CUBE
    ratios = RATIOS[::2] if quick else RATIOS
    rows = []
    for ratio in ratios:
        light = SphereLight(origin + ratio * radius * DIRECTION, radius / 4, [1.0, 1.0, 1.0])
        ref = reference_irradiance(
            mesh, black, rays=512 if quick else 2048, seed=1, vertices=ids, lights=[light]
        )
        row = {
            "ratio": ratio,
            "reference_noise": float(ref.stderr.mean() / ref.irradiance.mean()),
            "total": {},
            "near_field": {},
        }
        found = methods(light, points[ids], origin, samples4, samples8)
        ideal = estimate(transfer, *found["per-vertex SH"])
        for name, (sh, weights) in found.items():
            est = estimate(transfer, sh, weights)
            row["total"][name] = float(relative_error(est, ref).mean())
            row["near_field"][name] = float(np.abs(est - ideal).mean() / ideal.mean())
        rows.append(row)
    light = SphereLight(origin + 3 * radius * DIRECTION, radius / 4, [1.0, 1.0, 1.0])
    many = np.repeat(points, max(1, 200_000 // len(points)), axis=0)[:200_000]
    costs = {
        "single point": best_time(lambda: light.sh_at(origin[None], LMAX)),
        "distance weighting": best_time(
            lambda: (light.sh_at(origin[None], LMAX), distance_weights(light, many, origin))
        ),
        "radiance sampling K=8": best_time(lambda: sampled_sh(light, many, samples8, LMAX)),
    }
    return {
        "vertices": mesh.n_points,
        "sampled_vertices": len(ids),
        "object_radius": radius,
        "light_radius_over_object": 0.25,
        "lmax": LMAX,
        "rows": rows,
        "per_frame_seconds_200k": costs,
    }


FACE_SIZES = (8, 16, 32)
NEIGHBOUR_COUNTS = (1, 2, 3, 4)


def measure_neighbours(quick: bool) -> dict:
    """Per-frame cost of the neighbours' cube maps, and their accuracy per face size."""
    import pyvista as pv

    from shvis.mesh import prepare_mesh
    from shvis.render.neighbourhood import Neighbourhood
    from shvis.render.offscreen import offscreen_plotter
    from shvis.render.sh_actor import add_sh_mesh

    lmax = 4
    sky = np.zeros((n_coeffs(lmax), 3))
    sky[0] = np.sqrt(4 * np.pi)
    baked = bake(G.blob(8000 if quick else 30_000, seed=6), lmax, "shadowed", 64)
    lamp = SphereLight([0.0, 3.0, 1.0], 0.3, [20.0, 20.0, 20.0])
    costs = []
    plotter = offscreen_plotter((320, 240))
    try:
        for count in NEIGHBOUR_COUNTS:
            ctrls = [add_sh_mesh(plotter, baked, sky) for _ in range(count)]
            for k, ctrl in enumerate(ctrls):
                ctrl.set_translation([2.5 * k, 0.0, 0.0], render=False)
            for size in FACE_SIZES:
                hood = Neighbourhood(ctrls, face_size=size, emitters=[lamp])
                stats = time_stats(lambda h=hood: h.update(render=False), repeat=7)
                costs.append({"objects": count, "face_size": size, "seconds": stats})
                hood.close()
            for ctrl in ctrls:
                ctrl.remove()
    finally:
        plotter.close()

    def sphere(radius):
        mesh = pv.Sphere(radius=radius, theta_resolution=80, phi_resolution=80)
        return bake(prepare_mesh(mesh), lmax=8, mode="unshadowed")

    far = np.zeros((n_coeffs(8), 3))
    far[0] = np.sqrt(4 * np.pi)
    target, black = Body(sphere(0.05)), Body(sphere(0.5), albedo=0.0, translation=[1.0, 0, 0])
    zh = rotate_zonal(clamped_cosine_zh(8), np.array([[1.0, 0.0, 0.0]]))[0]
    accuracy = []
    for size in (*FACE_SIZES, 64):
        change = local_environment(0, [target, black], far, 8, size)
        facing = float(zh @ (far + change)[:, 0] / np.pi)
        accuracy.append({"face_size": size, "facing": facing, "exact": 0.75})
    return {"vertices_each": baked.n_points, "lmax": lmax, "costs": costs, "accuracy": accuracy}


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["neighbours"] = measure_neighbours(quick)
    results["quick"] = quick
    fig, axes = new_figure(ncols=3, width=4.8)
    rows = results["rows"]
    ratios = [r["ratio"] for r in rows]
    for ax, key, title, ylabel in (
        (
            axes[0],
            "near_field",
            "near-field error (vs per-vertex SH)",
            "mean |E - E_pv| / mean E_pv",
        ),
        (axes[1], "total", "against the ray-traced reference", "mean |E - E_ref| / mean E_ref"),
    ):
        for name in rows[0][key]:
            if key == "near_field" and name == "per-vertex SH":
                continue
            ax.loglog(ratios, [max(r[key][name], 1e-5) for r in rows], "o-", label=name)
        ax.axvline(5.0, color="grey", ls=":", lw=1, label="Lambert's five times")
        ax.set(xlabel="light distance / object radius", ylabel=ylabel, title=title)
        ax.legend(fontsize=6)
    costs = results["neighbours"]["costs"]
    for size in FACE_SIZES:
        rows_of = [c for c in costs if c["face_size"] == size]
        axes[2].plot(
            [c["objects"] for c in rows_of],
            [c["seconds"]["median"] * 1e3 for c in rows_of],
            "o-",
            label=f"{size}² faces",
        )
    axes[2].axhline(10.0, color="grey", ls=":", lw=1, label="10 ms")
    axes[2].set(
        xlabel="objects", ylabel="ms per update (median)", title="neighbours' cube maps per frame"
    )
    axes[2].legend(fontsize=6)
    return [
        write_json(out_dir / "dynamic.json", results),
        save_figure(fig, out_dir / "dynamic.png"),
    ]
