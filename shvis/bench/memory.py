"""``shvis bench memory``: peak memory of Dask bakes up to 10M vertices, results memory-mapped.

Each case is one :mod:`shvis.bench.memory_probe` process (its peak is its own): a
generated ridged torus (:func:`shvis.mesh.generate.large_torus`, built in numpy -- the
mesh preparation of real files is not what is measured), baked at lmax 4, shadowed, 16
rays on a LocalCluster of 2 one-thread workers and saved as ``.vtp``. The memory-mapped
cases are compared with the same bake holding its results in memory at the largest size.
What should hold: the client's own (anonymous) memory grows with the mesh, not with the
results; each worker holds the mesh and its Embree scene.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from shvis.bench.common import new_figure, save_figure, write_json

SIZES = (1_000_000, 3_000_000, 10_000_000)
RAYS = 16
WORKERS = 2


def run_probe(vertices: int, out: Path, mapped: bool = True) -> dict:
    """One :mod:`shvis.bench.memory_probe` run in a fresh process; its JSON."""
    cmd = [sys.executable, "-m", "shvis.bench.memory_probe", "--vertices", str(vertices)]
    cmd += ["--rays", str(RAYS), "--workers", str(WORKERS), "--out", str(out)]
    cmd += [] if mapped else ["--in-memory"]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"memory probe of {vertices} vertices failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    sizes = (200_000,) if quick else SIZES
    with tempfile.TemporaryDirectory(prefix="shvis-memory-") as scratch:
        cases = [run_probe(n, Path(scratch)) for n in sizes]
        cases.append(run_probe(sizes[-1], Path(scratch), mapped=False))
    results = {"quick": quick, "rays": RAYS, "workers": WORKERS, "cases": cases}
    fig, (ax,) = new_figure()
    mapped = [c for c in cases if c["memory_mapped"]]
    v = np.array([c["vertices"] for c in mapped], float)
    gib = 2.0**30
    ax.loglog(
        v, [c["phase_peak_anon"]["bake"] / gib for c in mapped], "o-", label="client: own, baking"
    )
    for key, label, style in (
        ("client_peak_anon", "client: own, any phase", "d-"),
        ("client_peak_rss", "client: peak RSS (with mapped pages)", "s--"),
        ("mesh_bytes", "mesh arrays", "k:"),
        ("result_bytes", "bake results", "r:"),
    ):
        ax.loglog(v, [c[key] / gib for c in mapped], style, label=label)
    ax.loglog(v, [max(c["worker_peak_rss"]) / gib for c in mapped], "^-", label="worker peak RSS")
    base = next(c for c in cases if not c["memory_mapped"])
    ax.loglog(
        [base["vertices"]],
        [base["phase_peak_anon"]["bake"] / gib],
        "x",
        ms=10,
        label="in memory: own, baking",
    )
    ax.set(
        xlabel="vertices",
        ylabel="GiB",
        title=f"Dask bake ({WORKERS} workers, {RAYS} rays, lmax 4), results memory-mapped",
    )
    ax.legend(fontsize=7)
    return [write_json(out_dir / "memory.json", results), save_figure(fig, out_dir / "memory.png")]
