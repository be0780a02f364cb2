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

Errors are ``|E - E_ref|`` (mean over RGB) over the mean reference irradiance.

Then the lights as real maps hold them (:func:`real_maps`): over every public map of
:mod:`shvis.bench.maps`, the *unshadowed* irradiance of 300 random normals against the
brute-force sum over every texel, pure SH against the hybrid (``extract_lights`` defaults,
the de-rung residual as displayed), at lmax 2 and 4: ``|E - E_ref|`` in luminance over the
mean. And shadowed (:func:`glow_sweep`): the demo scene under a synthetic sun whose glow
widens, and under a real sunny map, the hybrid with texel-sampled shadows against
:func:`~shvis.accuracy.reference.reference_irradiance` (its noise taken out).

Writes ``hybrid.json``, ``hybrid_error.png`` (error vs bake seconds) and
``hybrid_real_maps.png`` (per map, pure SH vs hybrid at lmax 2).
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np

from shvis.accuracy.error import relative_error
from shvis.accuracy.reference import reference_irradiance
from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.bake.light_visibility import light_irradiance, light_visibility
from shvis.bench.common import new_figure, save_figure, write_json
from shvis.bench.maps import public_maps
from shvis.lighting import synthetic as S
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.hdr_io import BadPixelWarning
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference
from shvis.lighting.lights import BASE_SHADOW_RAYS, extract_lights, shadow_ray_count
from shvis.lighting.report import load_environment
from shvis.lighting.tonemap import REC709
from shvis.mesh import generate as G
from shvis.mesh.rays import RayScene
from shvis.sh.euler import axis_rotation
from shvis.shading.shade import shade

#: (lmax, rays) of the shadowed bakes compared.
BAKES = ((2, 256), (4, 256), (8, 1024))
SHADOW_SAMPLES = BASE_SHADOW_RAYS
#: Band limits of the real-map table.
REAL_MAP_LMAXES = (2, 4)
#: Random normals each real map is judged on.
REAL_MAP_NORMALS = 300
#: Angular radii (degrees) of the widening glow about the synthetic sun (0: no glow).
GLOW_WIDTHS = (0.0, 3.0, 8.0, 15.0, 25.0)
#: The real sunny map of the shadowed check (Blender's sunrise world).
SUNNY_MAP = "blender-sunrise"
#: Rays of the shadowed check's reference.
GLOW_REFERENCE_RAYS = 4096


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
        hybrid = np.pi * shade(baked, split.residual_sh(lmax))[vertices] + direct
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


def map_error(estimate: np.ndarray, truth: np.ndarray) -> float:
    """``mean |E - E_ref| / mean E_ref`` in luminance over the normals."""
    e, t = estimate @ REC709, truth @ REC709
    return float(np.abs(e - t).mean() / t.mean())


def real_maps(quick: bool, lmaxes=REAL_MAP_LMAXES) -> dict:
    """Per public map: unshadowed irradiance error of pure SH and of the hybrid."""
    normals = np.random.default_rng(0).normal(size=(REAL_MAP_NORMALS, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    paths = public_maps()[:4] if quick else public_maps()
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BadPixelWarning)  # lossy EXRs: clamped, as loaded
        for path in paths:
            env = load_environment(str(path))
            truth = irradiance_reference(env, normals)
            split = extract_lights(env)
            row = {"map": path.stem, "lights": len(split.lights), "pure_sh": {}, "hybrid": {}}
            direct = sum(
                (x.irradiance_at(normals) for x in split.lights), np.zeros((len(normals), 3))
            )
            for lmax in lmaxes:
                pure = irradiance_from_sh(env.project(lmax), normals)
                hybrid = irradiance_from_sh(split.residual_sh(lmax), normals) + direct
                row["pure_sh"][str(lmax)] = map_error(pure, truth)
                row["hybrid"][str(lmax)] = map_error(hybrid, truth)
            rows.append(row)
    summary = {}
    for lmax in map(str, lmaxes):
        pure = np.array([r["pure_sh"][lmax] for r in rows])
        hybrid = np.array([r["hybrid"][lmax] for r in rows])
        summary[lmax] = {
            "pure_sh": {"mean": float(pure.mean()), "worst": float(pure.max())},
            "hybrid": {"mean": float(hybrid.mean()), "worst": float(hybrid.max())},
            "hybrid_worse_by_most": float((hybrid - pure).max()),
        }
    return {"normals": REAL_MAP_NORMALS, "maps": rows, "summary": summary}


def glow_sweep(quick: bool) -> dict:
    """Shadowed: the hybrid against the reference as a sun's glow widens, and a real map."""
    mesh = G.demo_scene(3000 if quick else 8000)
    ids = np.sort(
        np.random.default_rng(0).choice(mesh.n_points, 64 if quick else 256, replace=False)
    )
    lmax = 4
    transfer = BakedMesh.from_polydata(bake(mesh, lmax, "shadowed", 256, seed=1)).transfer[ids]
    sun = np.array([0.45, 0.6, 0.66]) / np.linalg.norm([0.45, 0.6, 0.66])

    def judge(env) -> dict:
        ref = reference_irradiance(mesh, env, rays=GLOW_REFERENCE_RAYS, seed=3, vertices=ids)
        split = extract_lights(env)
        visibility = light_visibility(mesh, split.lights, vertices=ids)
        hybrid = np.pi * transfer @ split.residual_sh(lmax) + light_irradiance(
            split.lights, visibility
        )
        pure = np.pi * transfer @ env.project(lmax)
        return {
            "lights": len(split.lights),
            "shadow_rays": [shadow_ray_count(x) for x in split.lights],
            "hybrid": float(relative_error(hybrid, ref).mean()),
            "pure_sh": float(relative_error(pure, ref).mean()),
            "reference_noise": float(ref.stderr.mean() / ref.irradiance.mean()),
        }

    rows = []
    for width in GLOW_WIDTHS[:2] if quick else GLOW_WIDTHS:
        sky = S.gradient() + S.cap(sun, 0.5, 60000.0)
        if width:
            kappa = 1.0 / (1.0 - np.cos(np.radians(width)))
            sky = sky + S.glow(sun, kappa=kappa, radiance=300.0)
        rows.append({"glow_deg": width, **judge(sky.to_environment(512 if quick else 1024))})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BadPixelWarning)
        sunny = load_environment(str(next(p for p in public_maps() if p.stem == SUNNY_MAP)))
    return {
        "mesh_vertices": mesh.n_points,
        "vertices_sampled": len(ids),
        "lmax": lmax,
        "reference_rays": GLOW_REFERENCE_RAYS,
        "glow": rows,
        "real_map": {"map": SUNNY_MAP, **judge(sunny)},
    }


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["real_maps"] = real_maps(quick)
    results["shadowed"] = glow_sweep(quick)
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
    maps = results["real_maps"]["maps"]
    wide, (bars,) = new_figure(width=max(6.0, 0.3 * len(maps)))
    x = np.arange(len(maps))
    for offset, key, label in ((-0.2, "pure_sh", "pure SH"), (0.2, "hybrid", "lights + SH")):
        bars.bar(x + offset, [100 * m[key]["2"] for m in maps], 0.4, label=label)
    bars.set_xticks(x, [m["map"] for m in maps], rotation=90, fontsize=6)
    bars.set(ylabel="unshadowed irradiance error at lmax 2 (%)", title="real HDR maps")
    bars.legend(fontsize=7)
    return [
        write_json(out_dir / "hybrid.json", results),
        save_figure(fig, out_dir / "hybrid_error.png"),
        save_figure(wide, out_dir / "hybrid_real_maps.png"),
    ]
