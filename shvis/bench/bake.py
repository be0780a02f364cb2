"""``shvis bench bake``: bake speed against bare Embree, scaling, and error vs rays.

Writes ``bake.json``, ``bake_rays_per_second.png``, ``bake_scaling.png`` and
``bake_speed_accuracy.png``. Meshes are generated cavity blobs (nothing downloaded).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bake import generate as G
from shvis.bake.embree import RayScene
from shvis.bake.settings import BakeSettings
from shvis.bake.transfer import RayPlan
from shvis.bench.common import new_figure, save_figure, write_json


def _bake_seconds(mesh, **kw) -> float:
    start = time.perf_counter()
    bake(mesh, **kw)
    return time.perf_counter() - start


def bare_embree_rate(mesh, rays: int, n_vertices: int, threads: int) -> float:
    """Occlusion rays per second of embreex alone on the bake's own rays.

    The rays of the first ``n_vertices`` come from the bake's :class:`RayPlan` (same
    pattern, twists, origins and chunks as ``bake(mesh, 4, "shadowed", rays)``), made
    before the clock starts; the chunks are traced on ``threads`` threads.
    """
    scene = RayScene(np.asarray(mesh.points), np.asarray(mesh.regular_faces))
    plan = RayPlan.of_mesh(mesh, BakeSettings(lmax=4, mode="shadowed", rays=rays))
    parts = []
    for start in plan.starts():
        if start >= n_vertices:
            break
        _, origins, dirs = plan.rays(start)
        parts.append((np.repeat(origins, plan.n_rays, axis=0), dirs.reshape(-1, 3)))
    total = sum(len(d) for _, d in parts)
    scene.occluded(parts[0][0][:10], parts[0][1][:10])  # commit the BVH outside the timing
    start = time.perf_counter()
    if threads == 1:
        for o, d in parts:
            scene.occluded(o, d)
    else:
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda p: scene.occluded(*p), parts))
    seconds = time.perf_counter() - start
    scene.close()
    return total / seconds


def bench_rates(quick: bool) -> dict:
    """The 200k goal mesh: bake time and ray rate per thread count, beside bare Embree."""
    n = 50_000 if quick else 200_000
    mesh = G.blob(n, seed=0)
    rays = 256
    out = {
        "vertices": mesh.n_points,
        "rays": rays,
        "threads": [],
        "bake_seconds": [],
        "bake_rays_per_s": [],
        "bare_rays_per_s": [],
    }
    sample = min(mesh.n_points, 50_000)
    cores = os.cpu_count() or 1
    # bake workers 1, one per core, and the default (two per core); bare Embree on at
    # most one thread per core (more does not trace faster)
    for threads in (1, cores, 2 * cores):
        seconds = _bake_seconds(mesh, lmax=4, mode="shadowed", rays=rays, threads=threads)
        out["threads"].append(threads)
        out["bake_seconds"].append(seconds)
        out["bake_rays_per_s"].append(mesh.n_points * rays / seconds)
        out["bare_rays_per_s"].append(bare_embree_rate(mesh, rays, sample, min(threads, cores)))
    start = time.perf_counter()
    bake(mesh, lmax=8, mode="unshadowed")
    out["unshadowed_lmax8_seconds"] = time.perf_counter() - start
    # conservative: the best bake rate against the best bare rate of any row
    out["fraction_of_bare"] = max(out["bake_rays_per_s"]) / max(out["bare_rays_per_s"])
    return out


def bench_scaling(quick: bool) -> dict:
    """Shadowed bake time vs vertex count (64 rays, lmax 4): it must be linear."""
    sizes = [10_000, 40_000, 160_000] if quick else [10_000, 40_000, 160_000, 400_000, 1_000_000]
    rows = []
    for n in sizes:
        mesh = G.blob(n, seed=1)
        rows.append(
            {
                "vertices": mesh.n_points,
                "seconds": _bake_seconds(mesh, lmax=4, mode="shadowed", rays=64),
            }
        )
    v = np.array([r["vertices"] for r in rows], float)
    s = np.array([r["seconds"] for r in rows])
    slope = float(np.polyfit(np.log(v), np.log(s), 1)[0])
    return {"rays": 64, "rows": rows, "loglog_slope": slope}


def bench_accuracy(quick: bool) -> dict:
    """Transfer and AO error vs rays per vertex, against a 16384-ray bake."""
    mesh = G.blob(2_000 if quick else 5_000, seed=2)
    ref = bake(mesh, lmax=4, mode="shadowed", rays=16384, seed=99)
    t_ref = np.asarray(ref["sh_transfer"], float)
    ao_ref = np.asarray(ref["ao"], float)
    out = {}
    for scheme in ("stratified", "fibonacci"):
        rows = []
        for rays in [16, 64, 256, 1024] + ([] if quick else [4096]):
            start = time.perf_counter()
            b = bake(mesh, lmax=4, mode="shadowed", rays=rays, scheme=scheme, seed=1)
            seconds = time.perf_counter() - start
            rows.append(
                {
                    "rays": rays,
                    "seconds": seconds,
                    "transfer_rms": float(np.sqrt(np.mean((b["sh_transfer"] - t_ref) ** 2))),
                    "ao_rms": float(np.sqrt(np.mean((b["ao"] - ao_ref) ** 2))),
                }
            )
        out[scheme] = rows
    return {"vertices": mesh.n_points, "reference_rays": 16384, "schemes": out}


def bench_memory() -> dict:
    """Peak resident memory of a 2M-vertex, 256-ray bake, in a fresh process."""
    code = (
        "import resource, json, time; from shvis.bake import generate as G, bake; "
        "m = G.blob(2_000_000, seed=5); t = time.perf_counter(); "
        "bake(m, lmax=4, mode='shadowed', rays=256); dt = time.perf_counter() - t; "
        "print(json.dumps({'vertices': m.n_points, 'seconds': dt, "
        "'peak_rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))"
    )
    res = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, check=True
    )
    return json.loads(res.stdout.strip().splitlines()[-1])


def _charts(results: dict, out_dir: Path) -> list[Path]:
    paths = []
    r = results["rates"]
    fig, (ax,) = new_figure()
    x = np.arange(len(r["threads"]))
    ax.bar(x - 0.2, np.array(r["bake_rays_per_s"]) / 1e6, 0.4, label="shvis bake (everything)")
    ax.bar(x + 0.2, np.array(r["bare_rays_per_s"]) / 1e6, 0.4, label="bare embreex, same rays")
    ax.set_xticks(x, [f"{t} worker(s)" for t in r["threads"]])
    ax.set(ylabel="M rays / s", title=f"{r['vertices']:,} vertices, {r['rays']} rays, lmax 4")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "bake_rays_per_second.png"))

    sc = results["scaling"]
    fig, (ax,) = new_figure()
    v = [row["vertices"] for row in sc["rows"]]
    s = [row["seconds"] for row in sc["rows"]]
    ax.loglog(v, s, "o-", label=f"bake, {sc['rays']} rays (slope {sc['loglog_slope']:.2f})")
    ax.loglog(v, np.array(v) * s[0] / v[0], "k:", label="linear")
    ax.set(xlabel="vertices", ylabel="seconds", title="bake time vs mesh size")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "bake_scaling.png"))

    acc = results["accuracy"]
    fig, axes = new_figure(2)
    for scheme, rows in acc["schemes"].items():
        rays = [row["rays"] for row in rows]
        axes[0].loglog(rays, [row["transfer_rms"] for row in rows], "o-", label=f"T, {scheme}")
        axes[0].loglog(rays, [row["ao_rms"] for row in rows], "s--", label=f"AO, {scheme}")
        axes[1].loglog(
            [row["seconds"] for row in rows],
            [row["ao_rms"] for row in rows],
            "s-",
            label=f"AO, {scheme}",
        )
    n = np.array([16, 4096], float)
    axes[0].loglog(n, 0.3 * n**-0.5, "k:", label="N^-1/2")
    axes[0].set(
        xlabel="rays per vertex",
        ylabel="RMS error vs 16384 rays",
        title=f"{acc['vertices']:,}-vertex blob",
    )
    axes[1].set(xlabel="bake seconds", ylabel="AO RMS error", title="speed vs accuracy")
    for ax in axes:
        ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / "bake_speed_accuracy.png"))
    return paths


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = {
        "rates": bench_rates(quick),
        "scaling": bench_scaling(quick),
        "accuracy": bench_accuracy(quick),
        "quick": quick,
    }
    if not quick:
        results["memory_2m"] = bench_memory()
    r = results["rates"]
    results["summary"] = {
        "vertices": r["vertices"],
        "bake_seconds": r["bake_seconds"][-1],
        "fraction_of_bare_embree": r["fraction_of_bare"],
        "unshadowed_lmax8_seconds": r["unshadowed_lmax8_seconds"],
        "scaling_slope": results["scaling"]["loglog_slope"],
        "memory_2m": results.get("memory_2m"),
    }
    return [write_json(out_dir / "bake.json", results), *_charts(results, out_dir)]
