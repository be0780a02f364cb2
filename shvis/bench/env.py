"""``shvis bench env``: projection, irradiance error, and lights out of the map.

Projection speed and accuracy, L2 irradiance error, and ``extract_lights`` + residual SH
against Debevec's median cut and pure SH.

Writes ``env.json``, ``env_projection_time.png``, ``env_scaling.png``,
``env_speed_accuracy.png``, ``env_irradiance.png`` and ``env_lights.png``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shvis.bench.common import (
    best_time,
    loglog_panel,
    loglog_slope,
    new_figure,
    save_figure,
    time_stats,
    write_json,
)
from shvis.lighting import synthetic as S
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference
from shvis.lighting.lights import extract_lights
from shvis.lighting.median_cut import median_cut_lights
from shvis.lighting.projection import project_latlong, project_latlong_dense
from shvis.sh import n_coeffs
from shvis.sh.basis import eval_basis
from shvis.sh.sampling import sample_sphere


def _map(width: int) -> np.ndarray:
    return S.sun_sky().to_environment(width)


def bench_time(quick: bool) -> dict:
    """Projection time vs resolution and lmax: separable, dense, cube (cached), MC."""
    widths = [256, 512, 1024] if quick else [256, 512, 1024, 2048]
    lmaxes = [2, 4, 8]
    out = {
        "widths": widths,
        "lmax": lmaxes,
        "separable": {},
        "separable_float64": {},
        "dense": {},
        "cube": {},
        "montecarlo_16k": {},
    }
    for lmax in lmaxes:
        for key in out:
            if isinstance(out[key], dict):
                out[key][str(lmax)] = []
        for width in widths:
            env = _map(width)
            img = env.data
            out["separable"][str(lmax)].append(best_time(lambda: project_latlong(img, lmax), 3))
            out["separable_float64"][str(lmax)].append(
                best_time(lambda: project_latlong(img, lmax, precision="float64"), 3)
            )
            dense_repeat = 1 if width >= 1024 else 2
            out["dense"][str(lmax)].append(
                best_time(lambda: project_latlong_dense(img, lmax), dense_repeat)
            )
            cube = env.to_cubemap()
            out["cube"][str(lmax)].append(best_time(lambda: cube.project(lmax), 3))
            out["montecarlo_16k"][str(lmax)].append(
                best_time(lambda: env.project(lmax, "montecarlo", n=16384, seed=0), 3)
            )
    goal_width = widths[-1]
    i = widths.index(goal_width)
    out["goal"] = {
        "width": goal_width,
        "lmax": 8,
        "separable_ms": out["separable"]["8"][i] * 1e3,
        "dense_ms": out["dense"]["8"][i] * 1e3,
        "speedup": out["dense"]["8"][i] / out["separable"]["8"][i],
    }
    img = _map(goal_width).data  # the goal case again: min / median / max of 5 runs each
    cached = _weighted_basis(*img.shape[:2], 8)  # the stronger baseline: no basis per call
    flat = img.reshape(-1, img.shape[2])
    for key, call in (
        ("separable", lambda: project_latlong(img, 8)),
        ("separable_float64", lambda: project_latlong(img, 8, precision="float64")),
        ("dense_cached", lambda: cached.T @ flat),
    ):
        out["goal"][f"{key}_stats_ms"] = {k: v * 1e3 for k, v in time_stats(call, repeat=5).items()}
    goal = out["goal"]
    goal["speedup_vs_cached"] = (
        goal["dense_cached_stats_ms"]["median"] / goal["separable_stats_ms"]["median"]
    )
    return out


def _weighted_basis(height: int, width: int, lmax: int) -> np.ndarray:
    """``Y(d_t) Omega_t`` of every lat-long texel (T, n), float32: the dense product's matrix.

    What a dense projection can precompute once; float32 like the default projection's
    image (1024 x 2048 at lmax 8: 0.7 GB).
    """
    dirs = latlong_directions(height, width).reshape(-1, 3)
    omega = np.repeat(latlong_row_solid_angles(height, width), width)
    out = np.empty((len(dirs), n_coeffs(lmax)), np.float32)
    step = 1 << 16
    for s in range(0, len(dirs), step):
        out[s : s + step] = eval_basis(dirs[s : s + step], lmax) * omega[s : s + step, None]
    return out


def bench_scaling(quick: bool) -> dict:
    """Default projection time vs texels (lmax 8) and vs lmax (1024 x 512), with slopes."""
    widths = [256, 512, 1024] if quick else [256, 512, 1024, 2048, 4096]
    by_size = []
    for width in widths:
        img = _map(width).data
        stats = time_stats(lambda: project_latlong(img, 8), repeat=3)
        by_size.append({"width": width, "texels": width * width // 2, "seconds": stats})
    img = _map(1024).data
    by_lmax = []
    for lmax in (2, 4, 8) if quick else (2, 4, 8, 16, 32):
        stats = time_stats(lambda: project_latlong(img, lmax), repeat=3)
        by_lmax.append({"lmax": lmax, "seconds": stats})
    return {
        "by_size": by_size,
        "texels_slope": loglog_slope(
            [r["texels"] for r in by_size], [r["seconds"]["min"] for r in by_size]
        ),
        "by_lmax": by_lmax,
        "lmax_slope": loglog_slope(
            [r["lmax"] for r in by_lmax], [r["seconds"]["min"] for r in by_lmax]
        ),
    }


def bench_speed_accuracy(quick: bool, lmax: int = 4) -> dict:
    """Error vs time: quadrature at several resolutions, stratified and MC at several N.

    The truth is the quadrature of the finest map, computed analytically-exact per texel.
    """
    fine = 2048 if not quick else 1024
    truth_env = _map(fine)
    truth = truth_env.project(lmax)
    norm = np.abs(truth).max()
    out = {"lmax": lmax, "truth_width": fine, "quadrature": [], "stratified": [], "montecarlo": []}
    for width in [64, 128, 256, 512] + ([] if quick else [1024]):
        env = _map(width)
        t = best_time(lambda: env.project(lmax), 3)
        out["quadrature"].append(
            {
                "n": width * width // 2,
                "seconds": t,
                "rel_error": float(np.abs(env.project(lmax) - truth).max() / norm),
            }
        )
    for method in ("stratified", "montecarlo"):
        for n in [256, 1024, 4096, 16384] + ([] if quick else [65536, 262144]):
            errs = [
                np.abs(truth_env.project(lmax, method, n=n, seed=s) - truth).max() / norm
                for s in range(3)
            ]
            t = best_time(lambda: truth_env.project(lmax, method, n=n, seed=0), 2)
            out[method].append({"n": n, "seconds": t, "rel_error": float(np.mean(errs))})
    return out


def bench_irradiance(quick: bool) -> dict:
    """L2 irradiance vs the brute-force reference on smooth and sun-dominated skies."""
    normals, _ = sample_sphere("fibonacci", 128 if quick else 512)
    skies = {
        "gradient": S.gradient(),
        "gradient_tilted": S.gradient(up=(0.3, 0.9, 0.2), zenith=(0.2, 0.4, 1.5)),
        "overcast_lobe": S.gradient() + S.lobe((0.0, 1.0, 0.0), 2, 1.5),
        "sky_with_glow": S.gradient() + S.glow((0.45, 0.6, 0.66), 8.0, 3.0),
        "sky_with_sharp_glow": S.gradient() + S.glow((0.45, 0.6, 0.66), 32.0, 12.0),
        "sun_2.5deg": S.sun_sky(),
        "sun_0.5deg": S.sun_sky(sun_radius_deg=0.5, sun_radiance=(20000.0, 18000.0, 16000.0)),
    }
    width = 512 if quick else 1024
    out = {}
    for name, sky in skies.items():
        env = sky.to_environment(width)
        ref = irradiance_reference(env, normals)
        rows = {}
        for lmax in (1, 2, 3, 4, 6, 8):
            approx = irradiance_from_sh(env.project(lmax), normals)
            rel = np.abs(approx - ref) / ref.mean(axis=0)
            rows[str(lmax)] = {"mean": float(rel.mean()), "max": float(rel.max())}
        out[name] = rows
    return out


def bench_lights(quick: bool) -> dict:
    """Unshadowed irradiance error of three ways to light with a map, vs the brute force.

    ``extract_lights`` (its lights + the residual in SH lmax 2), Debevec's median cut
    (2^k lights, the whole map) and pure SH (lmax 2, 4, 8), each with its time, on a sky
    with a real sun and on one without (a broad glow instead).
    """
    normals, _ = sample_sphere("fibonacci", 128 if quick else 512)
    width = 512 if quick else 1024
    skies = {
        "sun_2.5deg": S.sun_sky(),
        "sunless_glow": S.gradient() + S.glow((0.45, 0.6, 0.66), 8.0, 3.0),
    }
    out = {}
    for name, sky in skies.items():
        env = sky.to_environment(width)
        ref = irradiance_reference(env, normals)
        scale = ref.mean(axis=0)

        def error(approx, ref=ref, scale=scale) -> float:
            return float((np.abs(approx - ref) / scale).mean())

        rows: dict[str, list] = {"extract": [], "median_cut": [], "sh": []}
        for max_lights in (1, 2, 4, 8):
            split = extract_lights(env, max_lights=max_lights)
            approx = irradiance_from_sh(split.residual.project(2), normals)
            for light in split.lights:
                approx = approx + light.irradiance_at(normals)
            seconds = best_time(lambda m=max_lights: extract_lights(env, max_lights=m), 2)
            rows["extract"].append(
                {"lights": len(split.lights), "error": error(approx), "seconds": seconds}
            )
        for rounds in range(0, 9):
            lights = median_cut_lights(env, rounds)
            approx = sum(light.irradiance_at(normals) for light in lights)
            seconds = best_time(lambda r=rounds: median_cut_lights(env, r), 2)
            rows["median_cut"].append(
                {"lights": len(lights), "error": error(approx), "seconds": seconds}
            )
        for lmax in (2, 4, 8):
            approx = irradiance_from_sh(env.project(lmax), normals)
            seconds = best_time(lambda m=lmax: env.project(m), 3)
            rows["sh"].append({"lmax": lmax, "error": error(approx), "seconds": seconds})
        out[name] = rows
    return out


def _scaling_chart(sc: dict, out_dir: Path) -> Path:
    fig, axes = new_figure(2)
    for ax, rows, key, slope, label, title in (
        (axes[0], sc["by_size"], "texels", sc["texels_slope"], "lmax 8", "resolution"),
        (axes[1], sc["by_lmax"], "lmax", sc["lmax_slope"], "1024 x 512", "band limit"),
    ):
        loglog_panel(
            ax,
            [r[key] for r in rows],
            [r["seconds"]["min"] * 1e3 for r in rows],
            f"{label} (slope {slope:.2f})",
            key,
            "ms (best of 3)",
            f"projection vs {title}",
        )
    return save_figure(fig, out_dir / "env_scaling.png")


def _charts(results: dict, out_dir: Path) -> list[Path]:
    paths = [_scaling_chart(results["scaling"], out_dir)]
    t = results["time"]
    fig, axes = new_figure(2)
    for lmax in t["lmax"]:
        axes[0].loglog(
            t["widths"],
            np.array(t["separable"][str(lmax)]) * 1e3,
            "o-",
            label=f"separable l={lmax}",
        )
        axes[0].loglog(
            t["widths"], np.array(t["dense"][str(lmax)]) * 1e3, "s--", label=f"dense l={lmax}"
        )
        axes[1].loglog(
            t["widths"],
            np.array(t["cube"][str(lmax)]) * 1e3,
            "o-",
            label=f"cube (cached basis) l={lmax}",
        )
        axes[1].loglog(
            t["widths"],
            np.array(t["montecarlo_16k"][str(lmax)]) * 1e3,
            "^:",
            label=f"MC 16k l={lmax}",
        )
    axes[0].axhline(50, color="grey", ls=":", label="goal 50 ms (2048, l=8)")
    axes[0].set(xlabel="lat-long width (px)", ylabel="ms", title="lat-long projection")
    axes[1].set(
        xlabel="lat-long width (px), cube face = width/4",
        ylabel="ms",
        title="cube and Monte Carlo projection",
    )
    for ax in axes:
        ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / "env_projection_time.png"))

    sa = results["speed_accuracy"]
    fig, (ax,) = new_figure()
    for key, style in (("quadrature", "o-"), ("stratified", "s-"), ("montecarlo", "^-")):
        rows = sa[key]
        ax.loglog(
            [r["seconds"] * 1e3 for r in rows], [r["rel_error"] for r in rows], style, label=key
        )
    ax.set(
        xlabel="ms per projection",
        ylabel="max coefficient error / max |c|",
        title=f"speed vs accuracy, sun sky, l={sa['lmax']}",
    )
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "env_speed_accuracy.png"))

    irr = results["irradiance"]
    fig, (ax,) = new_figure()
    for name, rows in irr.items():
        ls = [int(k) for k in rows]
        ax.semilogy(ls, [rows[str(k)]["mean"] for k in ls], "o-", label=f"{name} mean")
        ax.semilogy(ls, [rows[str(k)]["max"] for k in ls], "x:", color=ax.lines[-1].get_color())
    ax.axhline(0.01, color="grey", ls=":")
    ax.axhline(0.05, color="grey", ls="--")
    ax.set(
        xlabel="lmax",
        ylabel="|E_sh - E_ref| / mean E_ref (o mean, x max)",
        title="irradiance error vs bands",
    )
    ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / "env_irradiance.png"))

    fig, axes = new_figure(len(results["lights"]))
    for ax, (name, rows) in zip(axes, results["lights"].items(), strict=True):
        for key, style, label in (
            ("extract", "o-", "extract_lights + residual SH l=2"),
            ("median_cut", "s--", "median cut (Debevec 2005)"),
        ):
            ax.loglog(
                [max(r["lights"], 0.8) for r in rows[key]],
                [r["error"] for r in rows[key]],
                style,
                label=label,
            )
        for r, ls in zip(rows["sh"], (":", "-.", "--"), strict=True):
            ax.axhline(r["error"], color="grey", ls=ls, label=f"pure SH l={r['lmax']}")
        ax.set(
            xlabel="directional lights",
            ylabel="mean |E - E_ref| / mean E_ref",
            title=f"unshadowed irradiance, {name}",
        )
        ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / "env_lights.png"))
    return paths


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = {
        "time": bench_time(quick),
        "scaling": bench_scaling(quick),
        "speed_accuracy": bench_speed_accuracy(quick),
        "irradiance": bench_irradiance(quick),
        "lights": bench_lights(quick),
        "quick": quick,
    }
    results["summary"] = {
        "projection_goal": results["time"]["goal"],
        "projection_texels_slope": results["scaling"]["texels_slope"],
        "projection_lmax_slope": results["scaling"]["lmax_slope"],
        "irradiance_l2": {k: v["2"] for k, v in results["irradiance"].items()},
    }
    return [write_json(out_dir / "env.json", results), *_charts(results, out_dir)]
