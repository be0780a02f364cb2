"""``shvis bench scale``: the Dask bake on 1, 2, 4 local worker processes, and a model.

Each case bakes a generated blob (lmax 4, shadowed, 256 rays) on a fresh
``LocalCluster`` of W one-thread worker processes; the local multi-threaded bake of the same
mesh is the baseline (same rays, same result bit for bit). This machine has ``cores``
cores, so the curve must flatten at W = cores: more processes only share them (and each
pays its own Embree scene build and the mesh transfer).

The model fitted to the measurements, ``T(W, V) = t0 + s V / min(W, cores)`` (least squares
over every case; ``t0`` the cluster's fixed cost per bake, ``s`` seconds per vertex on one
core), extrapolates to a cluster of W machines of this core's speed, one task slot each:
``T = t0 + s V / W`` -- an upper bound on the speed-up (no network, no stragglers).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bake.distributed import local_client
from shvis.bench.common import new_figure, save_figure, time_stats, write_json
from shvis.mesh import generate as G

WORKERS = (1, 2, 4)
SETTINGS = {"lmax": 4, "mode": "shadowed", "rays": 256}
#: Cluster sizes and mesh size the model is extrapolated to.
EXTRAPOLATE_WORKERS = (8, 32, 128)
EXTRAPOLATE_VERTICES = 10_000_000


def measure(quick: bool) -> dict:
    """Times per worker count and mesh size, the local baseline, and the fitted model."""
    sizes = (20_000,) if quick else (50_000, 200_000)
    repeat = 1 if quick else 2
    cores = os.cpu_count() or 1
    cases = []
    for n in sizes:
        mesh = G.blob(n, seed=4)
        local = time_stats(lambda m=mesh: bake(m, **SETTINGS), repeat=repeat, warmup=False)
        cases.append({"vertices": mesh.n_points, "workers": 0, "seconds": local})
        for w in WORKERS:
            with local_client(w) as client:
                stats = time_stats(
                    lambda m=mesh, c=client: bake(m, **SETTINGS, client=c),
                    repeat=repeat,
                    warmup=False,
                )
            cases.append({"vertices": mesh.n_points, "workers": w, "seconds": stats})
    dask = [c for c in cases if c["workers"]]
    x = np.array([c["vertices"] / min(c["workers"], cores) for c in dask], dtype=float)
    y = np.array([c["seconds"]["min"] for c in dask])
    s, t0 = np.polyfit(x, y, 1)
    model = {
        "t0": float(t0),
        "seconds_per_vertex": float(s),
        "extrapolated": {
            str(w): float(t0 + s * EXTRAPOLATE_VERTICES / w) for w in EXTRAPOLATE_WORKERS
        },
        "extrapolated_vertices": EXTRAPOLATE_VERTICES,
        "fit_residual_max": float(np.max(np.abs(t0 + s * x - y) / y)),
    }
    return {"cores": cores, "settings": SETTINGS, "cases": cases, "model": model}


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["quick"] = quick
    fig, (ax,) = new_figure()
    model = results["model"]
    cores = results["cores"]
    for k, n in enumerate(sorted({c["vertices"] for c in results["cases"]})):
        rows = [c for c in results["cases"] if c["vertices"] == n and c["workers"]]
        w = [c["workers"] for c in rows]
        ax.plot(w, [c["seconds"]["min"] for c in rows], "o", color=f"C{k}", label=f"{n:,} vertices")
        ws = np.linspace(1, max(WORKERS), 50)
        ax.plot(
            ws,
            model["t0"] + model["seconds_per_vertex"] * n / np.minimum(ws, cores),
            "-",
            color=f"C{k}",
            alpha=0.6,
        )
        local = next(c for c in results["cases"] if c["vertices"] == n and not c["workers"])
        ax.axhline(local["seconds"]["min"], color=f"C{k}", ls=":", lw=1)
    ax.axvline(cores, color="grey", ls="--", lw=1, label=f"{cores} cores")
    ax.set(
        xlabel="Dask worker processes",
        ylabel="bake seconds (best)",
        title="Dask bake: measured (dots), model (lines), local threads (dotted)",
    )
    ax.legend(fontsize=7)
    return [write_json(out_dir / "scale.json", results), save_figure(fig, out_dir / "scale.png")]
