"""``shvis bench bake``: bake speed against bare Embree, scaling, and error vs rays.

Writes ``bake.json``, ``bake_rays_per_second.png``, ``bake_scaling.png``,
``bake_speed_accuracy.png`` and ``bake_estimators.png`` (the complement and plain
estimators, error against rays and seconds). Meshes are generated cavity blobs and the demo
scene (nothing downloaded).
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
from shvis.bake.baked import BakedMesh
from shvis.bake.ray_plan import RayPlan, hemisphere_scene
from shvis.bake.settings import ESTIMATORS, SCHEMES, BakeSettings
from shvis.bake.traced import default_threads
from shvis.bench.common import (
    loglog_slope,
    min_median_max,
    new_figure,
    save_figure,
    time_stats,
    write_json,
)
from shvis.mesh import generate as G
from shvis.mesh.rays import RayScene


class BareEmbree:
    """embreex alone on the bake's very rays, made once before any clock starts.

    Every chunk's rays come from the bake's :class:`RayPlan` (same pattern, frames, origins,
    chunks and memory layout as ``bake(mesh, 4, "shadowed", rays)``). :meth:`trace` does
    what a bare embreex user must do for them -- build the scene from the mesh's arrays,
    then trace the chunks on ``threads`` threads as the bake's workers do -- and times the
    tracing alone as well (the scene-building share of the bake is then visible).
    """

    def __init__(self, mesh, rays: int) -> None:
        self.points = np.asarray(mesh.points)
        self.faces = np.asarray(mesh.regular_faces)
        plan = RayPlan.of_mesh(mesh, BakeSettings(lmax=4, mode="shadowed", rays=rays))
        self.parts = []
        for start in plan.starts():
            _, origins, dirs = plan.rays(start)
            self.parts.append((plan.ray_origins(origins), dirs.reshape(-1, 3)))

    def trace(self, threads: int) -> tuple[float, float]:
        """Seconds of (scene build + tracing, tracing alone) of every chunk on ``threads``."""
        start = time.perf_counter()
        scene = self._built(hemisphere_scene(self.points, self.faces))
        built = time.perf_counter()
        self._traced(scene, threads)
        end = time.perf_counter()
        return end - start, end - built

    def answers(self, threads: int, robust: bool) -> tuple[np.ndarray, float]:
        """Every ray's "blocked" with Embree's robust mode on or off, and the tracing seconds."""
        scene = self._built(RayScene(self.points, self.faces, robust=robust))
        start = time.perf_counter()
        blocked = self._traced(scene, threads)
        seconds = time.perf_counter() - start
        return np.concatenate(blocked), seconds

    def _built(self, scene: RayScene) -> RayScene:
        """``scene`` with its BVH built (by a first query)."""
        scene.occluded(self.parts[0][0][:1], self.parts[0][1][:1])
        return scene

    def _traced(self, scene: RayScene, threads: int) -> list[np.ndarray]:
        """Each chunk's "blocked", traced on ``threads`` threads as the bake's workers do.

        Closes ``scene``.
        """
        try:
            with ThreadPoolExecutor(threads) as pool:
                return list(pool.map(lambda p: scene.occluded(*p), self.parts))
        finally:
            scene.close()


def robust_mode(bare: BareEmbree, threads: int, repeat: int) -> dict:
    """What the bake's fast Embree mode buys and costs on its very rays.

    Tracing seconds with robust mode on and off (alternating, min / median / max) and how
    many of the rays' answers differ between the two.
    """
    seconds: dict[bool, list[float]] = {True: [], False: []}
    blocked: dict[bool, np.ndarray] = {}
    for _ in range(repeat):
        for robust in (True, False):
            blocked[robust], took = bare.answers(threads, robust)
            seconds[robust].append(took)
    return {
        "threads": threads,
        "robust_seconds": min_median_max(seconds[True]),
        "fast_seconds": min_median_max(seconds[False]),
        "fast_over_robust": min(seconds[False]) / min(seconds[True]),
        "rays": int(blocked[True].size),
        "rays_differing": int(np.count_nonzero(blocked[True] != blocked[False])),
    }


def _bake_stats(mesh, repeat: int, **kw) -> dict[str, float]:
    return time_stats(lambda: bake(mesh, **kw), repeat=repeat, warmup=False)


def bench_rates(quick: bool) -> dict:
    """The 200k goal mesh: bake and bare Embree on the same rays, per thread count.

    Bake and bare runs alternate (bake, bare, bake, bare, ...), so a slow spell of a shared
    machine hits both; each side's best and the ratio of each pair are recorded.
    """
    mesh = G.blob(20_000 if quick else 200_000, seed=0)
    rays, repeat = 256, 1 if quick else 3
    cores = os.cpu_count() or 1
    bare = BareEmbree(mesh, rays)
    rows = []
    # one worker, one per core (the default), and two per core
    for threads in sorted({1, cores, default_threads(), 2 * cores}):
        bake_times, bare_times, trace_times = [], [], []
        for _ in range(repeat):
            start = time.perf_counter()
            bake(mesh, lmax=4, mode="shadowed", rays=rays, threads=threads)
            bake_times.append(time.perf_counter() - start)
            whole, tracing = bare.trace(threads)
            bare_times.append(whole)
            trace_times.append(tracing)
        total = mesh.n_points * rays
        rows.append(
            {
                "threads": threads,
                "bake_seconds": min_median_max(bake_times),
                "bare_seconds": min_median_max(bare_times),
                "trace_seconds": min_median_max(trace_times),
                "bake_rays_per_s": total / min(bake_times),
                "bare_rays_per_s": total / min(bare_times),
                # same rays, same threads, the same work (scene + tracing), best of each
                "fraction_of_bare": min(bare_times) / min(bake_times),
                "pair_fractions": [b / k for b, k in zip(bare_times, bake_times, strict=True)],
                # against the tracing alone: what the scene build and the SH work cost
                "fraction_of_tracing": min(trace_times) / min(bake_times),
            }
        )
    unshadowed = _bake_stats(mesh, repeat, lmax=8, mode="unshadowed")
    default = next(r for r in rows if r["threads"] == default_threads())
    robust = robust_mode(bare, default_threads(), repeat)
    return {
        "vertices": mesh.n_points,
        "rays": rays,
        "scheme": BakeSettings().scheme,
        "repeat": repeat,
        "rows": rows,
        "default_threads": default_threads(),
        "fraction_of_bare_default": default["fraction_of_bare"],
        # conservative: the best bake rate against the best bare rate of any thread count
        "fraction_of_best_bare": max(r["bake_rays_per_s"] for r in rows)
        / max(r["bare_rays_per_s"] for r in rows),
        "unshadowed_lmax8_seconds": unshadowed,
        "robust_mode": robust,
    }


#: The thesis' meshes (tables 2 and 3): name, vertices, sashimi's AO + SH seconds, samples.
THESIS_MESHES = (
    ("bunny", 10_000, 5.0, 2.0, 1000),
    ("beethoven", 29_000, 12.0, 50.0, 10_000),
    ("harley", 68_000, 70.0, 90.0, 5000),
    ("VW Polo", 198_000, 317.0, 460.0, 10_000),
)


def bench_scaling(quick: bool) -> dict:
    """Bake time vs vertices (the thesis' sizes, 256 and 1024 rays) and vs rays (50k)."""
    repeat = 1 if quick else 3
    sizes = [10_000, 29_000] if quick else [m[1] for m in THESIS_MESHES]
    cases = [(n, 256) for n in sizes] + [(n, 1024) for n in sizes[:1] + sizes[2:3]]
    rows = []
    for n, rays in cases:
        mesh = G.blob(n, seed=1)
        stats = _bake_stats(mesh, repeat, lmax=4, mode="shadowed", rays=rays)
        rows.append({"target": n, "vertices": mesh.n_points, "rays": rays, "seconds": stats})
    by_rays = []
    mesh = G.blob(10_000 if quick else 50_000, seed=3)
    for rays in (16, 64, 256) if quick else (16, 64, 256, 1024):
        stats = _bake_stats(mesh, repeat, lmax=4, mode="shadowed", rays=rays)
        by_rays.append({"rays": rays, "seconds": stats})
    at256 = [r for r in rows if r["rays"] == 256]
    return {
        "rows": rows,
        "vertices_slope_256": loglog_slope(
            [r["vertices"] for r in at256], [r["seconds"]["min"] for r in at256]
        ),
        "rays_vertices": mesh.n_points,
        "by_rays": by_rays,
        "rays_slope": loglog_slope(
            [r["rays"] for r in by_rays], [r["seconds"]["min"] for r in by_rays]
        ),
    }


def bench_accuracy(quick: bool) -> dict:
    """Transfer and AO error vs rays per vertex, against a 16384-ray bake (default estimator)."""
    mesh = G.blob(2_000 if quick else 5_000, seed=2)
    ref = bake(mesh, lmax=4, mode="shadowed", rays=16384, seed=99)
    t_ref = np.asarray(BakedMesh.from_polydata(ref).transfer, float)
    ao_ref = np.asarray(BakedMesh.from_polydata(ref).ao, float)
    out = {}
    for scheme in ("stratified", "fibonacci"):
        rows = []
        for rays in [16, 64, 256, 1024] + ([] if quick else [4096]):
            start = time.perf_counter()
            b = BakedMesh.from_polydata(
                bake(mesh, lmax=4, mode="shadowed", rays=rays, scheme=scheme, seed=1)
            )
            seconds = time.perf_counter() - start
            rows.append(
                {
                    "rays": rays,
                    "seconds": seconds,
                    "transfer_rms": float(np.sqrt(np.mean((b.transfer - t_ref) ** 2))),
                    "ao_rms": float(np.sqrt(np.mean((b.ao - ao_ref) ** 2))),
                }
            )
        out[scheme] = rows
    return {
        "vertices": mesh.n_points,
        "reference_rays": 16384,
        "estimator": BakeSettings().estimator,
        "schemes": out,
    }


def _estimator_meshes(quick: bool) -> dict:
    """The estimators' meshes: the demo scene and a scanned-like object.

    The demo is a blob on its ground (contact shadows: most rays blocked there); no scanned
    mesh ships, so the scanned-like one is a cavity blob, dents all over it.
    """
    return {
        "demo": G.demo_scene(3_000 if quick else 20_000),
        "blob": G.blob(2_000 if quick else 10_000, seed=7, cavities=12),
    }


def _errors(baked, ref: BakedMesh) -> dict[str, float]:
    """RMS transfer and AO error, and the mean bent-normal angle (degrees) against ``ref``."""
    b = BakedMesh.from_polydata(baked)
    ref_bent = np.asarray(ref.bent_normal, float)
    live = np.linalg.norm(ref_bent, axis=1) > 0.5
    cos = np.einsum("ij,ij->i", np.asarray(b.bent_normal, float)[live], ref_bent[live])
    return {
        "transfer_rms": float(np.sqrt(np.mean((b.transfer - ref.transfer.astype(float)) ** 2))),
        "ao_rms": float(np.sqrt(np.mean((b.ao - ref.ao.astype(float)) ** 2))),
        "bent_mean_degrees": float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).mean()),
    }


def _plain_seconds_at(plain: list[dict], error: float) -> float | None:
    """Seconds the plain estimator needs for a transfer RMS ``error``.

    Log-log interpolation along its (seconds, error) rows; None beyond its rays (or where
    its error does not fall with every step).
    """
    e = np.log([row["transfer_rms"] for row in plain])
    t = np.log([row["seconds"] for row in plain])
    if not np.all(np.diff(e) < 0) or not e[-1] <= np.log(error) <= e[0]:
        return None
    return float(np.exp(np.interp(np.log(error), e[::-1], t[::-1])))


def _estimator_rows(
    mesh, ref: BakedMesh, scheme: str, rays_list: list[int], repeat: int
) -> dict[str, list[dict]]:
    """Per estimator, a row per rays: best seconds of ``repeat`` and :func:`_errors`.

    lmax 4, shadowed, seed 1: both estimators trace the very same rays; they alternate, so a
    slow spell of a shared machine hits both.
    """
    rows: dict[str, list[dict]] = {e: [] for e in ESTIMATORS}
    for rays in rays_list:
        seconds: dict[str, list[float]] = {e: [] for e in ESTIMATORS}
        baked = {}
        for _ in range(repeat):
            for estimator in ESTIMATORS:
                start = time.perf_counter()
                baked[estimator] = bake(
                    mesh, 4, "shadowed", rays, 1, scheme=scheme, estimator=estimator
                )
                seconds[estimator].append(time.perf_counter() - start)
        for estimator in ESTIMATORS:
            rows[estimator].append(
                {"rays": rays, "seconds": min(seconds[estimator])} | _errors(baked[estimator], ref)
            )
    return rows


def _compared(rows: dict[str, list[dict]], rays_list: list[int]) -> dict:
    """Complement over plain at equal rays, and the speed-up at equal transfer error."""
    c, p = rows["complement"], rows["plain"]
    speedup = [_plain_seconds_at(p, row["transfer_rms"]) for row in c]
    return {
        "rays": rays_list,
        "transfer_rms_ratio": [
            a["transfer_rms"] / b["transfer_rms"] for a, b in zip(c, p, strict=True)
        ],
        "bent_degrees_ratio": [
            a["bent_mean_degrees"] / b["bent_mean_degrees"] for a, b in zip(c, p, strict=True)
        ],
        "seconds_ratio": [a["seconds"] / b["seconds"] for a, b in zip(c, p, strict=True)],
        "equal_accuracy_speedup": [
            None if t is None else t / row["seconds"] for t, row in zip(speedup, c, strict=True)
        ],
    }


def bench_estimators(quick: bool) -> dict:
    """Both estimators (:class:`~shvis.bake.settings.Estimator`), both schemes, two meshes.

    :func:`_estimator_rows` per (mesh, scheme); errors against a plain Fibonacci bake of
    ``reference_rays`` (seed 99), whose own noise floors the errors at the most rays. Keys:
    ``meshes[name]`` holds ``vertices`` and ``schemes[scheme][estimator]`` (rows of
    ``rays``, ``seconds``, ``transfer_rms``, ``ao_rms``, ``bent_mean_degrees``);
    ``summary[name][scheme]`` (:func:`_compared`) the complement / plain ratios at equal
    rays (``transfer_rms_ratio``, ``bent_degrees_ratio``, ``seconds_ratio``) and
    ``equal_accuracy_speedup``: per complement row, the plain's seconds to the same
    transfer RMS (:func:`_plain_seconds_at`) over the complement's (None beyond the plain's
    rays).
    """
    rays_list = [16, 64, 256, 1024] + ([] if quick else [4096])
    reference_rays, repeat = (4096, 1) if quick else (16384, 3)
    meshes, summary = {}, {}
    for name, mesh in _estimator_meshes(quick).items():
        ref = BakedMesh.from_polydata(
            bake(mesh, lmax=4, mode="shadowed", rays=reference_rays, seed=99, estimator="plain")
        )
        schemes = {
            scheme: _estimator_rows(mesh, ref, scheme, rays_list, repeat) for scheme in SCHEMES
        }
        summary[name] = {scheme: _compared(rows, rays_list) for scheme, rows in schemes.items()}
        meshes[name] = {"vertices": mesh.n_points, "schemes": schemes}
    return {
        "lmax": 4,
        "seed": 1,
        "reference_rays": reference_rays,
        "repeat": repeat,
        "meshes": meshes,
        "summary": summary,
    }


def bench_memory() -> dict:
    """Peak resident memory of a 2M-vertex, 256-ray bake, in a fresh process."""
    code = (
        "import resource, json, time; from shvis.mesh import generate as G, bake; "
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
    x = np.arange(len(r["rows"]))
    for shift, key, label in (
        (-0.2, "bake_seconds", "shvis bake (everything)"),
        (0.2, "bare_seconds", "bare embreex: scene + the same rays"),
    ):
        total = r["vertices"] * r["rays"] / 1e6
        best = np.array([total / row[key]["min"] for row in r["rows"]])
        worst = np.array([total / row[key]["max"] for row in r["rows"]])
        ax.bar(x + shift, best, 0.4, yerr=[best - worst, 0 * best], capsize=3, label=label)
    ax.set_xticks(x, [f"{row['threads']} thread(s)" for row in r["rows"]])
    ax.set(
        ylabel="M rays / s (best; bar to slowest of the runs)",
        title=f"{r['vertices']:,} vertices, {r['rays']} rays, lmax 4, shadowed + AO + bent",
    )
    ax.legend(fontsize=8, loc="lower right")
    paths.append(save_figure(fig, out_dir / "bake_rays_per_second.png"))

    sc = results["scaling"]
    fig, axes = new_figure(2)
    for rays, style in ((256, "o-"), (1024, "s--")):
        rows = [row for row in sc["rows"] if row["rays"] == rays]
        v = [row["vertices"] for row in rows]
        s = [row["seconds"]["min"] for row in rows]
        label = f"{rays} rays"
        if rays == 256:
            label += f" (slope {sc['vertices_slope_256']:.2f})"
            memory = results.get("memory_2m")
            if memory:
                v, s = v + [memory["vertices"]], s + [memory["seconds"]]
        axes[0].loglog(v, s, style, label=label)
    axes[0].set(xlabel="vertices", ylabel="seconds (best of runs)", title="bake time vs mesh size")
    rows = sc["by_rays"]
    axes[1].loglog(
        [row["rays"] for row in rows],
        [row["seconds"]["min"] for row in rows],
        "o-",
        label=f"{sc['rays_vertices']:,} vertices (slope {sc['rays_slope']:.2f})",
    )
    axes[1].set(xlabel="rays per vertex", ylabel="seconds", title="bake time vs rays")
    for ax in axes:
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
    paths.append(estimators_chart(results["estimators"], out_dir))
    return paths


def estimators_chart(est: dict, out_dir: Path) -> Path:
    """``bake_estimators.png``: transfer RMS error against rays and against seconds.

    One pair of panels per mesh of :func:`bench_estimators`; colour is the estimator,
    line style the scheme.
    """
    fig, axes = new_figure(2 * len(est["meshes"]), width=4.6)
    colours = dict(zip(ESTIMATORS, ("C0", "C3"), strict=True))
    for (name, mesh), (by_rays, by_seconds) in zip(
        est["meshes"].items(), zip(axes[::2], axes[1::2], strict=True), strict=True
    ):
        for scheme, per_estimator in mesh["schemes"].items():
            style = "o-" if scheme == "fibonacci" else "s--"
            for estimator, rows in per_estimator.items():
                label, err = f"{estimator}, {scheme}", [row["transfer_rms"] for row in rows]
                kw = {"color": colours[estimator], "label": label}
                by_rays.loglog([row["rays"] for row in rows], err, style, **kw)
                by_seconds.loglog([row["seconds"] for row in rows], err, style, **kw)
        title = f"{name}, {mesh['vertices']:,} vertices"
        by_rays.set(
            xlabel="rays per vertex",
            ylabel=f"transfer RMS vs {est['reference_rays']} plain rays",
            title=title,
        )
        by_seconds.set(xlabel="bake seconds (best)", ylabel="transfer RMS", title=title)
    for ax in axes:
        ax.legend(fontsize=7)
    return save_figure(fig, out_dir / "bake_estimators.png")


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = {
        "rates": bench_rates(quick),
        "scaling": bench_scaling(quick),
        "accuracy": bench_accuracy(quick),
        "estimators": bench_estimators(quick),
        "quick": quick,
    }
    if not quick:
        results["memory_2m"] = bench_memory()
    r = results["rates"]
    results["summary"] = {
        "vertices": r["vertices"],
        "bake_seconds_default": next(
            row["bake_seconds"] for row in r["rows"] if row["threads"] == r["default_threads"]
        ),
        "fraction_of_bare_default": r["fraction_of_bare_default"],
        "fraction_of_best_bare": r["fraction_of_best_bare"],
        "vertices_slope_256": results["scaling"]["vertices_slope_256"],
        "rays_slope": results["scaling"]["rays_slope"],
        "memory_2m": results.get("memory_2m"),
    }
    return [write_json(out_dir / "bake.json", results), *_charts(results, out_dir)]
