"""``shvis bench accuracy``: error against time for every light model, with Pareto fronts.

Three generated scenes (or ``--mesh``/``--env``... through :func:`measure_scene`): the demo
blob on its plane under

* **sun sky**: the built-in gradient sky with a 2.5 degree sun;
* **overcast**: the same gradient, no sun;
* **night**: a dark sky with 24 small lamps of random brightness (more than the 8 lights
  a model may take out: the rest stays in the SH).

For each, :func:`shvis.accuracy.plan.plan` judges pure SH and the hybrid (the map's brightest
lights taken out, shadowed, plus the residual's SH) at every lmax x rays x scheme on a
vertex subsample against the SH-free MIS reference, cost = predicted bake seconds + 900
frames of per-frame CPU work. **Direct** is the reference's own estimator at the bake's
ray counts (no SH at all: MIS rays looking the map up), timed on the subsample and scaled
to the mesh: what the same rays buy without a band limit -- but traced again whenever the
light turns.

With ``--versus mitsuba`` (:func:`versus_mitsuba`), an independent path tracer on the same
axes: Mitsuba 3's per-vertex MIS irradiance (:mod:`shvis.bench.mitsuba_irradiance`) at
:data:`MITSUBA_SPP` samples per vertex, each solve of the whole mesh timed, judged against
the same reference on the same vertices; for each, shvis's cheapest candidate at least as
accurate, baked for real on the whole mesh and its relighting frame timed -- the cost of
one picture against the cost of every later one.

Also measured, for the issue's numbers: **unshadowed** irradiance of pure SH and the hybrid
on 2000 Fibonacci normals against every texel of the map (exact), and on a 200k-vertex
mesh the frame time of hybrid lmax 2 against pure SH lmax 4 (camera turning: nothing is
retraced), the lights' visibility retrace (the light turned in the object frame), plain
VTK shading with and without VTK's shadow-map pass (the GPU alternative to tracing the
shadows: it costs every frame) and the plan's wall time.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pyvista as pv
from matplotlib.ticker import FormatStrFormatter, LogLocator

from shvis.accuracy.error import relative_error, vertex_relative_error
from shvis.accuracy.plan import plan
from shvis.accuracy.reference import reference_irradiance
from shvis.bake import bake
from shvis.bake.light_visibility import LightShadows, light_visibility
from shvis.bench.common import new_figure, save_figure, time_stats, write_json
from shvis.bench.mitsuba_irradiance import mitsuba_irradiance, require_mitsuba
from shvis.bench.render import SIZE, frame_stats
from shvis.lighting import synthetic as S
from shvis.lighting.environment import Environment
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference
from shvis.lighting.lights import extract_lights
from shvis.mesh import generate as G
from shvis.render.offscreen import offscreen_plotter
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh.euler import axis_rotation
from shvis.sh.sampling import sample_sphere

#: The rays of the "direct" estimator (as the bakes').
DIRECT_RAYS = (64, 256, 1024)
REFERENCE_RAYS = 8192
SAMPLE = 256
#: Frames timed per model (camera turning 2 degrees each).
FRAMES = 9
TOL = 0.01
#: Mitsuba's samples per vertex on the chart (each one map and one cosine sample).
MITSUBA_SPP = (4, 8, 16, 32, 64, 128, 256)
#: Mitsuba's samples per vertex of its own check of the reference (the subsample only).
MITSUBA_CHECK_SPP = 4096
#: The comparisons ``--versus`` knows.
VERSUS = ("mitsuba",)


def scenes(width: int) -> dict[str, Environment]:
    """The generated skies (lat-long, ``width`` texels around)."""
    turn = axis_rotation("y", np.radians(160.0))  # the demo's sun, behind the blob
    sky = S.gradient((0.35, 0.55, 1.1), (0.9, 0.95, 1.05), (0.22, 0.2, 0.18))
    rng = np.random.default_rng(7)
    night = S.gradient((0.01, 0.012, 0.02), (0.03, 0.03, 0.035), (0.005, 0.005, 0.005))
    for _ in range(24):
        d = rng.normal(size=3)
        d[1] = abs(d[1]) + 0.1  # above the horizon
        night = night + S.cap(d, 1.0, float(rng.uniform(20, 400)) * np.array([1.0, 0.8, 0.55]))
    return {
        "sun sky": S.sun_sky().to_environment(width).rotated(turn),
        "overcast": sky.to_environment(width).rotated(turn),
        "night": night.to_environment(width),
    }


def direct_points(mesh, env, ids, reference, rays=DIRECT_RAYS) -> list[dict]:
    """The MIS estimator at ``rays``: its error and its time scaled to the whole mesh."""
    out = []
    for n in rays:
        t0 = time.perf_counter()
        est = reference_irradiance(mesh, env, rays=n, seed=11, vertices=ids)
        seconds = (time.perf_counter() - t0) * mesh.n_points / len(ids)
        rel = relative_error(est.irradiance, reference)
        out.append(
            {
                "rays": n,
                "cost": seconds,
                "mean": float(rel.mean()),
                "p99": float(np.percentile(rel, 99)),
            }
        )
    return out


def _frame_seconds(baked, light, lmax: int, lights=()) -> dict:
    """Frame stats of the SH shader showing ``baked`` (camera turning, nothing retraced)."""
    plotter = offscreen_plotter(SIZE)
    try:
        add_sh_mesh(plotter, baked, light[: (lmax + 1) ** 2], lmax=lmax, lights=lights)
        set_view(plotter, baked, "iso")
        return frame_stats(plotter, FRAMES)
    finally:
        plotter.close()


def _shvis_model(mesh, env, row: dict) -> dict:
    """``row``'s candidate made for real on the whole mesh: bake seconds and frame stats."""
    t0 = time.perf_counter()
    baked = bake(mesh, row["lmax"], "shadowed", row["rays"], scheme=row["scheme"])
    lights = ()
    if row["lights"]:
        split = extract_lights(env, max_lights=row["lights"])
        lights = split.lights
        light_visibility(baked, lights)  # the lights' first shadow rays, as the plan counts
        light = split.residual_sh(row["lmax"])
    else:
        light = env.project(row["lmax"])
    seconds = time.perf_counter() - t0
    return {
        **{k: row[k] for k in ("lights", "lmax", "rays", "scheme", "mean", "vertex")},
        "bake_seconds": seconds,
        "frame": _frame_seconds(baked, light, row["lmax"], lights),
        "turn_seconds_counted": row["turn_seconds"],
    }


def versus_mitsuba(mesh, env, ids, check, rows: list[dict], spp=MITSUBA_SPP) -> dict:
    """Mitsuba 3 at ``spp`` against the same reference, and shvis's models that match it.

    Each Mitsuba point: the whole mesh solved and timed, its ``mean``/``vertex`` errors on
    ``ids`` against ``check``. ``matches``: per point, the cheapest of ``rows`` (by the
    plan's counted cost) whose mean error is at most Mitsuba's, made for real
    (:func:`_shvis_model`); ``None`` where no candidate is that accurate. ``front``: the
    candidates no other beats in both counted bake seconds and mean error, made for real
    (their measured seconds to the first picture for the chart). ``check``:
    Mitsuba at :data:`MITSUBA_CHECK_SPP` on ``ids`` against the reference (both noisy: the
    figure bounds their disagreement).
    """
    require_mitsuba()
    mitsuba_irradiance(mesh, env, 4, vertices=ids[:64])  # the kernels' first compile
    points = []
    for n in spp:
        solve = mitsuba_irradiance(mesh, env, n, seed=n)
        est = solve.irradiance[ids]
        rel = relative_error(est, check)
        points.append(
            {
                "spp": n,
                "rays": 2 * n,
                "cost": solve.seconds,
                "mean": float(rel.mean()),
                "p99": float(np.percentile(rel, 99)),
                "vertex": float(vertex_relative_error(est, check).mean()),
            }
        )
    made: dict[tuple, dict] = {}

    def make(row: dict) -> dict:
        key = (row["lights"], row["lmax"], row["rays"], row["scheme"])
        if key not in made:
            made[key] = _shvis_model(mesh, env, row)
        return made[key]

    matches = []
    for p in points:
        good = [r for r in rows if r["mean"] <= p["mean"]]
        matches.append(make(min(good, key=lambda r: r["cost"])) if good else None)
    by_bake = {(r["bake_seconds"], r["mean"]): r for r in rows}
    front = [make(by_bake[point]) for point in pareto(list(by_bake))]
    agree = mitsuba_irradiance(mesh, env, MITSUBA_CHECK_SPP, seed=1, vertices=ids)
    return {
        "spp": list(spp),
        "points": points,
        "matches": matches,
        "front": front,
        "check_spp": MITSUBA_CHECK_SPP,
        "check_mean": float(relative_error(agree.irradiance, check).mean()),
    }


def measure_scene(
    mesh, env, sample: int = SAMPLE, quick: bool = False, versus: str | None = None
) -> dict:
    """Every candidate of the plan and the direct estimator on one scene (and Mitsuba)."""
    kwargs = {"lmaxes": (1, 2, 4), "rays": (64, 256)} if quick else {}
    t0 = time.perf_counter()
    result = plan(mesh, env, TOL, sample=sample, reference_rays=1024 if quick else 4096, **kwargs)
    seconds = time.perf_counter() - t0
    ids = result.reference.vertices
    check = reference_irradiance(
        mesh, env, rays=1024 if quick else REFERENCE_RAYS, seed=5, vertices=ids
    )
    rows = [
        {
            **e.candidate.__dict__,
            "mean": e.mean_error,
            "p99": e.p99_error,
            "vertex": e.vertex_error,
            "bake_seconds": e.bake_seconds,
            "frame_seconds": e.frame_seconds,
            "turn_seconds": e.turn_seconds,
            "cost": e.cost,
        }
        for e in result.evaluations
    ]
    out = {
        "vertices": mesh.n_points,
        "sample": len(ids),
        "lights_found": result.found,
        "light_flux_fraction": _light_fraction(env, result.split),
        "plan_seconds": seconds,
        "chosen": rows[result.evaluations.index(result.chosen)],
        "met": result.met,
        "candidates": rows,
        "direct": direct_points(mesh, env, ids, check, (64, 256) if quick else DIRECT_RAYS),
        "reference_noise": result.reference_noise(),
    }
    if versus == "mitsuba":
        spp = MITSUBA_SPP[:3] if quick else MITSUBA_SPP
        out["mitsuba"] = versus_mitsuba(mesh, env, ids, check, rows, spp)
    return out


def _light_fraction(env: Environment, split) -> float:
    total = env.project(0)[0].mean()
    rest = split.residual.project(0)[0].mean()
    return float(1.0 - rest / total) if total > 0 else 0.0


def unshadowed(env: Environment, normals: int = 2000) -> dict:
    """Unshadowed irradiance of pure SH and the hybrid on normals against every texel."""
    n, _ = sample_sphere("fibonacci", normals)
    exact = irradiance_reference(env, n)
    split = extract_lights(env)
    scale = exact.mean()
    out = {}
    for lmax in (2, 4, 8):
        pure = irradiance_from_sh(env.project(lmax), n)
        hybrid = irradiance_from_sh(split.residual_sh(lmax), n) + sum(
            light.irradiance_at(n) for light in split.lights
        )
        out[str(lmax)] = {}
        for name, est in (("pure_sh", pure), ("hybrid", hybrid)):
            rel = np.abs(est - exact).mean(axis=1) / scale
            out[str(lmax)][name] = {"mean": float(rel.mean()), "p99": float(np.percentile(rel, 99))}
    return out


def frame_costs(env: Environment, vertices: int) -> dict:
    """Frame times of hybrid lmax 2 and pure SH lmax 4 on a big blob, and the retrace."""
    mesh = G.blob(vertices, seed=2)
    baked = bake(mesh, 4, "shadowed", 16)
    split = extract_lights(env)
    t0 = time.perf_counter()
    plan(baked, env, TOL)
    plan_seconds = time.perf_counter() - t0
    out = {"vertices": baked.n_points, "plan_seconds": plan_seconds}
    for name, lmax, light, lights in (
        ("pure_sh_l4", 4, env.project(4), ()),
        ("hybrid_l2", 2, split.residual_sh(2), split.lights),
    ):
        out[name] = _frame_seconds(baked, light, lmax, lights)
    for name, shadow_maps in (("vtk_plain", False), ("vtk_shadow_maps", True)):
        plotter = offscreen_plotter(SIZE)  # the alternative: VTK's own shadow-map pass
        try:
            plotter.add_mesh(mesh, color="white", smooth_shading=True)
            plotter.add_light(pv.Light(position=tuple(split.lights[0].direction), positional=False))
            if shadow_maps:
                plotter.enable_shadows()
            set_view(plotter, baked, "iso")
            out[name] = frame_stats(plotter, FRAMES)
        finally:
            plotter.close()
    shadows = LightShadows(baked)
    turns = iter(range(1, 1000))

    def retrace() -> None:
        R = axis_rotation("y", 0.01 * next(turns))
        shadows.visibility([light.rotated(R) for light in split.lights])

    out["visibility_retrace"] = time_stats(retrace, repeat=3)
    out["lights"] = len(split.lights)
    out["shadow_samples"] = shadows.samples
    shadows.close()
    out["ratio_median"] = out["hybrid_l2"]["median"] / out["pure_sh_l4"]["median"]
    return out


def measure(quick: bool, versus: str | None = None) -> dict:
    """Every scene, the unshadowed figures and the frame costs."""
    mesh = G.demo_scene(8000 if quick else 30_000)
    skies = scenes(512 if quick else 1024)
    return {
        "scenes": {
            name: measure_scene(mesh, env, quick=quick, versus=versus)
            for name, env in skies.items()
        },
        "unshadowed_sun_sky": unshadowed(skies["sun sky"]),
        "frame": frame_costs(skies["sun sky"], 20_000 if quick else 200_000),
    }


def pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats in both cost and error, by cost."""
    front, best = [], float("inf")
    for cost, error in sorted(points):
        if error < best:
            front.append((cost, error))
            best = error
    return front


def run_on(
    out_dir: Path, mesh: str, env: str, quick: bool = False, versus: str | None = None
) -> list[Path]:
    """The accuracy chart of one user scene: ``mesh`` (a file or ``"demo"``) under ``env``.

    Writes ``accuracy_user.json`` and ``accuracy_user_pareto.png`` (the committed report
    keeps the generated scenes).
    """
    from shvis.lighting.report import load_environment
    from shvis.mesh import load_mesh

    scene = G.demo_scene() if mesh == "demo" else load_mesh(mesh)
    results = {"scenes": {f"{Path(mesh).name} / {Path(env).name}": measure_scene(
        scene, load_environment(env), quick=quick, versus=versus)}, "quick": quick}  # fmt: skip
    return _write(Path(out_dir), results, "accuracy_user")


def run(out_dir: Path, quick: bool = False, versus: str | None = None) -> list[Path]:
    """Run the suite (with ``versus="mitsuba"``: and the path tracer); the files written."""
    results = measure(quick, versus)
    results["quick"] = quick
    return _write(Path(out_dir), results, "accuracy")


def _write(out_dir: Path, results: dict, stem: str) -> list[Path]:
    fig, axes = new_figure(ncols=len(results["scenes"]), width=4.6, height=4.0)
    for ax, (name, scene) in zip(axes, results["scenes"].items(), strict=True):
        families = {
            "pure SH": [c for c in scene["candidates"] if not c["lights"]],
            f"{scene['lights_found']} light(s) + SH": [
                c for c in scene["candidates"] if c["lights"]
            ],
            "direct (MIS rays, no SH)": scene["direct"],
        }
        for colour, (label, rows) in zip(("C0", "C1", "C2"), families.items(), strict=True):
            if not rows:
                continue
            points = [(r["cost"], r["mean"]) for r in rows]
            ax.loglog(*zip(*points, strict=True), ".", color=colour, alpha=0.35)
            front = pareto(points)
            ax.loglog(*zip(*front, strict=True), "o-", color=colour, label=label)
        chosen = scene["chosen"]
        ax.loglog(chosen["cost"], chosen["mean"], "k*", ms=12, label="plan's choice")
        ax.axhline(TOL, color="grey", ls=":", lw=1)
        ax.set(xlabel="seconds (bake + 900 frames)", ylabel="mean relative error", title=name)
        ax.legend(fontsize=6)
    written = [
        write_json(out_dir / f"{stem}.json", results),
        save_figure(fig, out_dir / f"{stem}_pareto.png"),
    ]
    if any("mitsuba" in scene for scene in results["scenes"].values()):
        written.append(_versus_figure(results, out_dir / f"{stem}_versus_mitsuba.png"))
    return written


def _versus_figure(results: dict, path: Path) -> Path:
    """Error against the seconds to the first picture: Mitsuba's solves, shvis's models."""
    scenes_ = {name: sc for name, sc in results["scenes"].items() if "mitsuba" in sc}
    fig, axes = new_figure(ncols=len(scenes_), width=4.6, height=4.0)
    for ax, (name, scene) in zip(axes, scenes_.items(), strict=True):
        versus = scene["mitsuba"]
        pts = versus["points"]
        ax.loglog([p["cost"] for p in pts], [p["mean"] for p in pts], "s-", color="C3",
                  label="Mitsuba 3 MIS, one solve (4..256 spp)")  # fmt: skip
        front = sorted(versus["front"], key=lambda m: m["bake_seconds"])
        ax.loglog([m["bake_seconds"] for m in front], [m["mean"] for m in front], "-",
                  color="grey", lw=1)  # fmt: skip
        for m in front:
            ax.loglog(m["bake_seconds"], m["mean"], "o", color="C1" if m["lights"] else "C0")
        ax.plot([], [], "o", color="C0", label="shvis pure SH, baked (measured)")
        ax.plot([], [], "o", color="C1", label="shvis lights + SH, baked (measured)")
        ax.xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        ax.xaxis.set_minor_formatter(FormatStrFormatter("%g"))
        ax.set(xlabel="seconds to the first picture (shvis: bake; Mitsuba: solve)",
               ylabel="mean relative error", title=name)  # fmt: skip
        ax.legend(fontsize=6)
    return save_figure(fig, path)
