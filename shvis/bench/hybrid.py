"""``shvis bench hybrid``: the sun's shadow, pure shadowed SH against lights + SH.

On the demo scene under the built-in sun sky turned as in the demo (sun behind the blob),
the direct irradiance at a random subset of vertices is computed three ways:

* the **reference**: every texel of the 1024 x 512 map, its exact solid angle, its cosine
  and an Embree visibility ray -- no Monte Carlo, no band limit (direct light only, as the
  shadowed transfer models it);
* **pure SH**: shadowed transfer baked at lmax 2 / 4 / 8 (Fibonacci rays), times the map's
  coefficients;
* **hybrid**: the same transfer times the *residual* map's coefficients
  (:func:`shvis.lighting.extract_lights`), plus each light's irradiance times its
  per-vertex cosine visibility over its disc
  (:func:`shvis.bake.light_visibility.light_visibility`).

Errors are ``|E - E_ref|`` (mean over RGB) over the mean reference irradiance. Writes
``hybrid.json`` and ``hybrid_error.png`` (error vs bake seconds).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bake.light_visibility import light_irradiance, light_visibility
from shvis.bench.common import new_figure, save_figure, write_json
from shvis.lighting import synthetic as S
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.lights import extract_lights
from shvis.mesh import generate as G
from shvis.mesh.rays import RayScene
from shvis.sh.euler import axis_rotation
from shvis.shading.shade import shade

#: (lmax, rays) of the shadowed bakes compared.
BAKES = ((2, 256), (4, 256), (8, 1024))
SHADOW_SAMPLES = 32


def every_texel_irradiance(mesh, env, vertices: np.ndarray) -> np.ndarray:
    """Direct irradiance (V, 3) at ``vertices``: every texel, with visibility (Embree)."""
    h, w, _ = env.data.shape
    dirs = latlong_directions(h, w).reshape(-1, 3) @ env.orientation.T
    omega = np.repeat(latlong_row_solid_angles(h, w), w)
    radiance = env.data.reshape(-1, 3).astype(np.float64)
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    lift = 1e-4 * float(np.linalg.norm(np.ptp(points, axis=0)))
    scene = RayScene(points, np.asarray(mesh.regular_faces))
    out = np.zeros((len(vertices), 3))
    try:
        for i, v in enumerate(vertices):
            cosine = dirs @ normals[v]
            up = np.flatnonzero(cosine > 0)
            origins = np.repeat((points[v] + lift * normals[v])[None], len(up), axis=0)
            free = ~scene.occluded(origins, dirs[up])
            out[i] = (radiance[up] * (cosine[up] * omega[up] * free)[:, None]).sum(axis=0)
    finally:
        scene.close()
    return out


def measure(quick: bool) -> dict:
    """Errors and times of pure SH and the hybrid against the reference."""
    mesh = G.demo_scene()
    env = S.sun_sky().to_environment(512 if quick else 1024)
    env = env.rotated(axis_rotation("y", np.radians(160.0)))  # the demo's sun
    vertices = np.random.default_rng(1).choice(mesh.n_points, 60 if quick else 300, replace=False)
    start = time.perf_counter()
    ref = every_texel_irradiance(mesh, env, vertices)
    ref_seconds = time.perf_counter() - start

    def error(estimate: np.ndarray) -> dict:
        rel = np.abs(estimate - ref).mean(axis=1) / ref.mean()
        return {"mean": float(rel.mean()), "p99": float(np.percentile(rel, 99))}

    start = time.perf_counter()
    split = extract_lights(env)
    visibility = light_visibility(mesh, split.lights, samples=SHADOW_SAMPLES)[vertices]
    lights_seconds = time.perf_counter() - start
    direct = light_irradiance(split.lights, visibility)
    rows = []
    for lmax, rays in BAKES[:2] if quick else BAKES:
        start = time.perf_counter()
        baked = bake(mesh, lmax, "shadowed", rays, scheme="fibonacci")
        bake_seconds = time.perf_counter() - start
        pure = np.pi * shade(baked, env.project(lmax))[vertices]  # T includes the 1/pi
        hybrid = np.pi * shade(baked, split.residual.project(lmax))[vertices] + direct
        rows.append(
            {
                "lmax": lmax,
                "rays": rays,
                "bake_seconds": bake_seconds,
                "pure_sh": error(pure),
                "hybrid": error(hybrid),
            }
        )
    return {
        "vertices_sampled": len(vertices),
        "mesh_vertices": mesh.n_points,
        "map": list(env.data.shape[:2]),
        "lights": [
            {"radius_deg": float(np.degrees(light.radius)), "direction": light.direction.tolist()}
            for light in split.lights
        ],
        "shadow_samples": SHADOW_SAMPLES,
        "lights_seconds": lights_seconds,
        "reference_seconds": ref_seconds,
        "bakes": rows,
    }


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["quick"] = quick
    fig, (ax,) = new_figure()
    for key, style, label, colour in (
        ("pure_sh", "o", "pure shadowed SH", "C0"),
        ("hybrid", "s", "hybrid: 1 light + residual SH", "C1"),
    ):
        x = [r["bake_seconds"] for r in results["bakes"]]
        for stat, line in (("mean", "-"), ("p99", ":")):
            ax.loglog(
                x,
                [r[key][stat] for r in results["bakes"]],
                style + line,
                color=colour,
                label=f"{label}, {stat}",
            )
    for r in results["bakes"]:
        ax.annotate(f"l={r['lmax']}, {r['rays']} rays", (r["bake_seconds"], r["pure_sh"]["mean"]))
    ax.set(
        xlabel="bake seconds (the hybrid adds the light's shadow rays)",
        ylabel="|E - E_ref| / mean E_ref",
        title="direct irradiance under a sun, demo scene",
    )
    ax.legend(fontsize=7)
    return [
        write_json(out_dir / "hybrid.json", results),
        save_figure(fig, out_dir / "hybrid_error.png"),
    ]
