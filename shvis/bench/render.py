"""``shvis bench render``: SH frame time vs plain PyVista shading, and the per-frame CPU work.

Writes ``render.json``, ``render_frame_time.png`` and ``render_scaling.png``. Frames are
rendered offscreen at 1024 x 768 through EGL (Mesa llvmpipe here), each followed by
``WaitForCompletion`` so the time covers the GPU work; the camera turns a little every frame.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bench.common import (
    best_time,
    loglog_panel,
    loglog_slope,
    median_interval,
    min_median_max,
    new_figure,
    save_figure,
    write_json,
)
from shvis.lighting import synthetic as S
from shvis.mesh import generate as G
from shvis.render.offscreen import offscreen_plotter
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh.sampling import random_rotation

SIZE = (1024, 768)


def frame_seconds(plotter) -> float:
    """Seconds of one render, waited for, after turning the camera by 2 degrees."""
    plotter.camera.Azimuth(2.0)
    start = time.perf_counter()
    plotter.ren_win.Render()
    plotter.ren_win.WaitForCompletion()
    return time.perf_counter() - start


def frame_times_of(plotter, frames: int) -> list[float]:
    """Seconds of each of ``frames`` renders with a slowly turning camera."""
    return [frame_seconds(plotter) for _ in range(frames)]


def frame_stats(plotter, frames: int) -> dict[str, float]:
    """Seconds per frame over ``frames`` renders after a first one (min/median/max)."""
    plotter.render()
    plotter.screenshot()  # first render: shader compile, uploads
    return min_median_max(frame_times_of(plotter, frames))


def frame_times(mesh, baked_by_lmax: dict, light, frames: int, multisamples: int) -> dict:
    """Plain PyVista shading vs SH shading of the same mesh, per lmax (frame stats).

    Every case's plotter is made first (shaders compiled, data uploaded by a first
    render); then the cases take turns frame by frame -- ``frames`` steps, each rendering
    one frame of every case, the order rotating by one each step -- so a slow spell of a
    shared machine hits the frames of one step alike. ``out[key]["seconds"]`` keeps every
    frame in step order: frame ``i`` of two cases were rendered side by side in time.
    """
    plotters = {}
    plain = offscreen_plotter(SIZE, multisamples)
    plain.add_mesh(mesh, color="white", smooth_shading=True)
    set_view(plain, mesh, "iso")
    plotters["plain"] = plain
    out = {}
    for lmax, baked in baked_by_lmax.items():
        p = offscreen_plotter(SIZE, multisamples)
        ctrl = add_sh_mesh(p, baked, light[: (lmax + 1) ** 2], exposure=-3.0)
        set_view(p, baked, "iso")
        plotters[f"sh_l{lmax}"] = p
        out[f"path_l{lmax}"] = ctrl.path
    for p in plotters.values():
        p.render()
        p.screenshot()  # first render: shader compile, uploads
    keys = list(plotters)
    times: dict[str, list[float]] = {key: [] for key in keys}
    for step in range(frames):
        for key in keys[step % len(keys) :] + keys[: step % len(keys)]:
            times[key].append(frame_seconds(plotters[key]))
    for key, p in plotters.items():
        out[key] = min_median_max(times[key])
        out[key]["seconds"] = times[key]
        p.close()
    return out


def step_ratios(case: dict, base: dict) -> list[float]:
    """Frame ``i`` of ``case`` over frame ``i`` of ``base`` (:func:`frame_times` steps)."""
    return [a / b for a, b in zip(case["seconds"], base["seconds"], strict=True)]


def rotation_upload_times(baked_by_lmax: dict, light) -> dict:
    """CPU seconds of rotating the light and uploading the uniform, per lmax."""
    out = {}
    for lmax, baked in baked_by_lmax.items():
        p = offscreen_plotter((64, 64))
        ctrl = add_sh_mesh(p, baked, light[: (lmax + 1) ** 2])
        rotations = [random_rotation(s) for s in range(16)]
        state = {"i": 0}

        def step():
            state["i"] += 1
            ctrl.set_rotation(rotations[state["i"] % 16], render=False)  # rotate + upload

        out[str(lmax)] = best_time(step, repeat=5, number=50)
        p.close()
    return out


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    sizes = [20_000, 200_000] if quick else [20_000, 200_000, 1_000_000]
    lmaxes = [2, 4] if quick else [2, 4, 6, 10]
    frames = 5 if quick else 60  # per case, interleaved
    light = S.sun_sky().to_environment(512).project(max(lmaxes))
    results: dict = {
        "size": list(SIZE),
        "frames": frames,
        "meshes": {},
        "quick": quick,
    }
    upload = None
    for n in sizes:
        mesh = G.blob(n, seed=0)
        baked = {lmax: bake(mesh, lmax, "unshadowed") for lmax in lmaxes}
        row = {"vertices": mesh.n_points, "no_msaa": frame_times(mesh, baked, light, frames, 0)}
        if n == 200_000:
            row["msaa8"] = frame_times(mesh, {4: baked[4]}, light, frames, 8)
            upload = rotation_upload_times(baked, light)
        results["meshes"][str(n)] = row
    results["rotation_upload_seconds"] = upload
    r200 = results["meshes"]["200000"]["no_msaa"]
    verts = [row["vertices"] for row in results["meshes"].values()]
    results["vertices_slope"] = {
        key: loglog_slope(
            verts, [row["no_msaa"][key]["median"] for row in results["meshes"].values()]
        )
        for key in ["plain", *(f"sh_l{lmax}" for lmax in lmaxes)]
    }
    results["lmax_slope_200k"] = loglog_slope(
        lmaxes, [r200[f"sh_l{lmax}"]["median"] for lmax in lmaxes]
    )
    pairs = step_ratios(r200["sh_l4"], r200["plain"])
    results["summary"] = {
        # the frames of one step were rendered side by side in time: their ratio is the
        # least disturbed by the machine's drift; the median over steps is the figure
        "ratio_sh_l4_to_plain_200k": float(np.median(pairs)),
        "ratio_sh_l4_to_plain_200k_steps": {
            "quartiles": [float(q) for q in np.percentile(pairs, [25, 75])],
            "median_95": list(median_interval(pairs)),  # how well the figure is known
            **min_median_max(pairs),
        },
        "ratio_of_medians_sh_l4_to_plain_200k": r200["sh_l4"]["median"] / r200["plain"]["median"],
        "vertices_slope": results["vertices_slope"],
        "lmax_slope_200k": results["lmax_slope_200k"],
        "rotation_upload_ms": {k: v * 1e3 for k, v in (upload or {}).items()},
    }
    fig, axes = new_figure(2)
    for row in results["meshes"].values():
        t = row["no_msaa"]
        axes[0].plot(
            lmaxes,
            [t[f"sh_l{lmax}"]["median"] * 1e3 for lmax in lmaxes],
            "o-",
            label=f"SH, {row['vertices']:,} vtx",
        )
        axes[0].axhline(
            t["plain"]["median"] * 1e3,
            ls=":",
            color=axes[0].lines[-1].get_color(),
            label=f"plain PyVista, {row['vertices']:,} vtx",
        )
    axes[0].set(
        xlabel="lmax", ylabel="ms per frame (1024 x 768, no MSAA)", title="frame time, llvmpipe"
    )
    axes[0].legend(fontsize=7)
    if upload:
        axes[1].plot([int(k) for k in upload], [v * 1e3 for v in upload.values()], "o-")
        axes[1].axhline(1.0, color="grey", ls=":", label="goal 1 ms @ l=4")
        axes[1].axhline(5.0, color="grey", ls="--", label="goal 5 ms @ l=10")
        axes[1].set(xlabel="lmax", ylabel="ms per frame", title="light rotation + uniform upload")
        axes[1].legend(fontsize=7)
    return [
        write_json(out_dir / "render.json", results),
        save_figure(fig, out_dir / "render_frame_time.png"),
        _scaling_chart(results, lmaxes, out_dir),
    ]


def _scaling_chart(results: dict, lmaxes: list[int], out_dir: Path) -> Path:
    """Frame time vs vertices per shading, and vs lmax at 200k, log-log with slopes."""
    fig, axes = new_figure(2)
    rows = list(results["meshes"].values())
    verts = [row["vertices"] for row in rows]
    for key in ["plain", *(f"sh_l{lmax}" for lmax in lmaxes)]:
        label = "plain PyVista" if key == "plain" else f"SH l={key[4:]}"
        axes[0].loglog(
            verts,
            [row["no_msaa"][key]["median"] * 1e3 for row in rows],
            "o-" if key != "plain" else "k:",
            label=f"{label} (slope {results['vertices_slope'][key]:.2f})",
        )
    axes[0].set(xlabel="vertices", ylabel="ms per frame (median)", title="frame time vs mesh size")
    axes[0].legend(fontsize=7)
    r200 = results["meshes"]["200000"]["no_msaa"]
    loglog_panel(
        axes[1],
        lmaxes,
        [r200[f"sh_l{lmax}"]["median"] * 1e3 for lmax in lmaxes],
        f"200k vertices (slope {results['lmax_slope_200k']:.2f})",
        "lmax",
        "ms per frame (median)",
        "frame time vs band limit",
    )
    return save_figure(fig, out_dir / "render_scaling.png")
