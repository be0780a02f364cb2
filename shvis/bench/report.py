"""``shvis bench report``: the benchmark JSON files turned into one Markdown report.

Every number in the report is read from a suite's JSON (``sh.json``, ``env.json``,
``bake.json``, ``render.json``, ``app.json``, ``hybrid.json``, ``accuracy.json``,
``scale.json``, ``memory.json``, ``keyframes.json``, ``dynamic.json``, ``turn.json``); nothing
is measured here, so the same JSON always gives the same bytes. Charts are linked from the
results folder, relative to the report. The thesis' own timings (sashimi, 2004) are the
only constants.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from shvis.bench import SUITES
from shvis.bench.bake import THESIS_MESHES
from shvis.bench.render import SIZE as SIZE_OF_RENDER
from shvis.io_utils import atomic_path


def sig(x: float, digits: int = 3) -> str:
    """``x`` with ``digits`` significant figures (exponent form below 1e-3)."""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(x))))
    return f"{x:.{decimals}f}"


def ms(seconds: float) -> str:
    """Seconds as milliseconds, 3 significant figures."""
    return f"{sig(seconds * 1e3)} ms"


def secs(seconds: float) -> str:
    """Seconds, 3 significant figures."""
    return f"{sig(seconds)} s"


def pct(fraction: float, digits: int = 2) -> str:
    """A fraction as per cent."""
    return f"{sig(fraction * 100, digits)} %"


def stats(s: dict[str, float], unit: Callable[[float], str] = ms) -> str:
    """``min / median / max`` of a :func:`~shvis.bench.common.time_stats` dict."""
    return " / ".join(unit(s[k]) for k in ("min", "median", "max"))


def table(header: Iterable[str], rows: Iterable[Iterable[Any]]) -> list[str]:
    """A Markdown table."""
    header = list(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def _machine(data: dict) -> list[str]:
    m = data.get("machine", {})
    libs = ", ".join(f"{k} {v}" for k, v in sorted(m.get("libraries", {}).items()) if v)
    quick = " — **quick run, not for quoting**" if data.get("quick") else ""
    load = m.get("load_average")
    busy = f", load average {load[0]:.1f} at the start" if load else ""
    return [
        f"Measured {m.get('time', '?')} at commit `{m.get('commit', '?')}` on "
        f"{m.get('cpu', '?')} ({m.get('cpus', '?')} CPUs{busy}), Python "
        f"{m.get('python', '?')}; {libs}{quick}.",
        "",
    ]


def _charts(rel: str, names: Iterable[str]) -> list[str]:
    return [f"![{name}]({rel}/{name})" for name in names] + [""]


def _sh(d: dict, rel: str) -> list[str]:
    out = ["## SH core — `shvis bench sh`", "", *_machine(d)]
    goal = d["basis"]["goal"]
    rows = []
    for lmax in ("4", "8"):
        for threads, label in (("one_thread", "one thread"), ("all_threads", "all cores")):
            t = goal[lmax][threads]
            rows.append(
                [
                    f"lmax {lmax}, {label}",
                    ms(t["recurrence"]),
                    ms(t["auto"]),
                    ms(t["sphericart_raw"]),
                    f"{sig(t['recurrence'] / t['sphericart_raw'])}×",
                    f"{sig(t['auto'] / t['sphericart_raw'])}×",
                ]
            )
    n = d["basis"]["n_directions"]
    out += table(
        [
            f"basis, {n:,} directions",
            "recurrence",
            "auto",
            "sphericart raw",
            "recurrence / sphericart",
            "auto / sphericart",
        ],
        rows,
    )
    rot = d["rotation"]
    rows = []
    for lmax in (4, 10, 20):
        if lmax in rot["lmax"]:
            i = rot["lmax"].index(lmax)
            rows.append(
                [
                    f"lmax {lmax}",
                    ms(rot["ivanic_ruedenberg"][i]),
                    ms(rot["euler_reference"][i]),
                    ms(rot["rotate_rgb"][i]),
                ]
            )
    out += table(
        ["SH rotation", "Ivanic–Ruedenberg blocks", "Euler zxzxz reference", "apply to RGB"], rows
    )
    proj = d["projection"]
    wanted = [4096, 65536]
    rows = []
    for scheme, entries in proj["schemes"].items():
        cells = []
        for target in wanted:
            best = min(entries, key=lambda e, t=target: abs(e["n"] - t))
            cells.append(f"{sig(best['rel_error'], 2)} (N = {best['n']})")
        rows.append([scheme, *cells])
    out += table(
        [f"projection error, lmax {proj['lmax']}", "N ≈ 4096", "N ≈ 65536"],
        rows,
    )
    return out + _charts(
        rel, ["sh_basis.png", "sh_rotation.png", "sh_projection.png", "sh_failures.png"]
    )


def _env(d: dict, rel: str) -> list[str]:
    out = ["## Environments — `shvis bench env`", "", *_machine(d)]
    t = d["time"]
    labels = {
        "separable": "separable, float32 row product (default)",
        "separable_float64": "separable, float64 row product",
        "dense": "dense texel × coefficient product",
        "cube": "cube map, cached basis (face = W/4)",
        "montecarlo_16k": "Monte Carlo, 16k samples",
    }
    widths = t["widths"]
    out += table(
        ["projection, lmax 8", *(f"{w}×{w // 2}" for w in widths)],
        [[label, *(ms(x) for x in t[key]["8"])] for key, label in labels.items()],
    )
    goal = t["goal"]
    s32, s64 = goal["separable_stats_ms"], goal["separable_float64_stats_ms"]
    out += [
        f"Goal case {goal['width']}×{goal['width'] // 2}, lmax {goal['lmax']}, 5 runs "
        f"(min / median / max): default {stats(s32, lambda x: f'{sig(x)} ms')}; float64 row "
        f"product {stats(s64, lambda x: f'{sig(x)} ms')}; dense product "
        f"{sig(goal['dense_ms'])} ms, {sig(goal['speedup'])}× the default's best."
        + (
            " The dense product with its basis cached (one (texels × n) float32 matrix, "
            f"made once): {stats(goal['dense_cached_stats_ms'], lambda x: f'{sig(x)} ms')}, "
            f"{sig(goal['speedup_vs_cached'])}× the default (medians)."
            if "dense_cached_stats_ms" in goal
            else ""
        ),
        "",
    ]
    if "scaling" in d:
        sc = d["scaling"]
        out += table(
            ["default projection", *(f"{r['width']}×{r['width'] // 2}" for r in sc["by_size"])],
            [["lmax 8, best of 3", *(ms(r["seconds"]["min"]) for r in sc["by_size"])]],
        )
        out += table(
            ["default projection, 1024×512", *(f"lmax {r['lmax']}" for r in sc["by_lmax"])],
            [["best of 3", *(ms(r["seconds"]["min"]) for r in sc["by_lmax"])]],
        )
        out += [
            f"Log-log slopes: time ∝ texels^{sig(sc['texels_slope'])}, "
            f"∝ lmax^{sig(sc['lmax_slope'])}.",
            "",
        ]
    irr = d["irradiance"]
    out += table(
        ["L2 irradiance vs every texel (mean / max relative)", "lmax 2", "lmax 4", "lmax 8"],
        [
            [sky, *(f"{pct(r[l]['mean'])} / {pct(r[l]['max'])}" for l in ("2", "4", "8"))]
            for sky, r in irr.items()
        ],
    )
    lights = d.get("lights")
    if lights:
        rows = []
        for sky, r in lights.items():
            ex = r["extract"][-1]
            cut = {e["lights"]: e["error"] for e in r["median_cut"]}
            sh = {e["lmax"]: e["error"] for e in r["sh"]}
            rows.append(
                [
                    sky,
                    f"{pct(ex['error'])} ({ex['lights']} light(s), {ms(ex['seconds'])})",
                    " / ".join(pct(cut[k]) for k in (16, 64, 256) if k in cut),
                    " / ".join(pct(sh[k]) for k in (2, 4, 8)),
                ]
            )
        out += table(
            [
                "unshadowed irradiance, mean error",
                "extract_lights + residual SH lmax 2",
                "median cut 16 / 64 / 256 lights",
                "pure SH lmax 2 / 4 / 8",
            ],
            rows,
        )
    return out + _charts(
        rel,
        [
            "env_projection_time.png",
            "env_scaling.png",
            "env_speed_accuracy.png",
            "env_irradiance.png",
            "env_lights.png",
        ],
    )


def _bake(d: dict, rel: str) -> list[str]:
    out = ["## Baking — `shvis bench bake`", "", *_machine(d)]
    r = d["rates"]
    out += [
        f"{r['vertices']:,} vertices, {r['rays']} {r.get('scheme', 'stratified')} rays, lmax 4, "
        "shadowed transfer + AO + bent "
        f"normals in one pass, {r['repeat']} runs each, bake and bare alternating (min / median / "
        "max); bare embreex builds the scene from the mesh's arrays and traces the bake's very "
        "rays (same origins, directions, chunks, layout and threads) — the same work; the "
        "last column sets the bake against the tracing alone (scene built before the clock):",
        "",
    ]
    rows = []
    for row in r["rows"]:
        rows.append(
            [
                f"{row['threads']}"
                + (" (default)" if row["threads"] == r["default_threads"] else ""),
                stats(row["bake_seconds"], secs),
                stats(row["bare_seconds"], secs),
                f"{sig(row['bake_rays_per_s'] / 1e6)} / {sig(row['bare_rays_per_s'] / 1e6)}",
                pct(row["fraction_of_bare"]),
                " / ".join(pct(f) for f in row.get("pair_fractions", [])) or "—",
                f"{stats(row['trace_seconds'], secs)}: {pct(row['fraction_of_tracing'])}",
            ]
        )
    out += table(
        [
            "threads",
            "bake",
            "bare embreex",
            "M rays/s bake / bare (best)",
            "bare best / bake best",
            "each run's pair (bake, then bare)",
            "tracing alone: best / bake best",
        ],
        rows,
    )
    default = next(row for row in r["rows"] if row["threads"] == r["default_threads"])
    build = (
        f" Building the Embree scene (bare embreex less its tracing, medians, default threads): "
        f"{secs(default['bare_seconds']['median'] - default['trace_seconds']['median'])}."
    )
    out += [
        f"Best bake rate against the best bare rate of any thread count: "
        f"{pct(r['fraction_of_best_bare'])}.{build} Unshadowed (closed form, no rays), lmax 8: "
        f"{stats(r['unshadowed_lmax8_seconds'], secs)}.",
        "",
        *_robust_mode(r["robust_mode"]),
    ]
    sc = d["scaling"]
    by_case = {(row["target"], row["rays"]): row for row in sc["rows"]}
    rows = []
    for name, n, ao_s, sh_s, samples in THESIS_MESHES:
        cells = []
        for rays in (256, 1024):
            row = by_case.get((n, rays))
            cells.append(
                f"{secs(row['seconds']['min'])} ({row['vertices']:,} vertices)" if row else "—"
            )
        rows.append(
            [f"{name} {n // 1000}k", f"{sig(ao_s)} s + {sig(sh_s)} s ({samples:,})", *cells]
        )
    memory = d.get("memory_2m")
    if memory:
        rows.append(
            [
                "2M",
                "—",
                f"{secs(memory['seconds'])} ({memory['vertices']:,} vertices, one run; "
                f"peak memory {sig(memory['peak_rss_mb'] / 1024)} GB)",
                "—",
            ]
        )
    out += table(
        [
            "mesh (generated, thesis sizes)",
            "sashimi 2004: AO + SH (samples)",
            "shvis, 256 rays (best of runs)",
            "shvis, 1024 rays",
        ],
        rows,
    )
    out += [
        f"Log-log slopes: time ∝ vertices^{sig(sc['vertices_slope_256'])} (256 rays), "
        f"∝ rays^{sig(sc['rays_slope'])} ({sc['rays_vertices']:,} vertices; "
        f"{', '.join(str(x['rays']) for x in sc['by_rays'])} rays: "
        f"{', '.join(secs(x['seconds']['min']) for x in sc['by_rays'])}).",
        "",
    ]
    acc = d["accuracy"]
    rows = []
    for scheme, entries in acc["schemes"].items():
        by_rays = {e["rays"]: e for e in entries}
        rows.append(
            [scheme]
            + [
                f"{sig(by_rays[k]['ao_rms'], 2)} / {sig(by_rays[k]['transfer_rms'], 2)}"
                if k in by_rays
                else "—"
                for k in (64, 256, 1024)
            ]
        )
    out += table(
        [
            f"RMS error vs a {acc['reference_rays']}-ray bake ({acc['vertices']:,} vertices), "
            "AO / T",
            "64 rays",
            "256 rays",
            "1024 rays",
        ],
        rows,
    )
    return out + _charts(
        rel, ["bake_rays_per_second.png", "bake_scaling.png", "bake_speed_accuracy.png"]
    )


def _robust_mode(m: dict) -> list[str]:
    """The bake's scene without Embree's robust mode: time saved, answers changed."""
    return [
        f"Embree's robust mode (watertight edges) on the bake's rays, {m['threads']} threads, "
        f"tracing alone: on {stats(m['robust_seconds'], secs)}, off (as the bake traces) "
        f"{stats(m['fast_seconds'], secs)} = {pct(m['fast_over_robust'])} of the time; rays "
        f"whose answer differs: {m['rays_differing']:,} of {m['rays']:,}.",
        "",
    ]


def _render(d: dict, rel: str) -> list[str]:
    out = ["## Rendering — `shvis bench render`", "", *_machine(d)]
    w, h = d["size"]
    meshes = list(d["meshes"].values())
    keys = [k for k in meshes[0]["no_msaa"] if k == "plain" or k.startswith("sh_l")]
    header = ["vertices", *("plain PyVista" if k == "plain" else f"SH l={k[4:]}" for k in keys)]
    rows = []
    for row in meshes:
        t = row["no_msaa"]
        rows.append(
            [
                f"{row['vertices']:,}",
                *(
                    ms(t[k]["median"])
                    + ("" if k == "plain" else f" ({t.get('path_l' + k[4:], '')})")
                    for k in keys
                ),
            ]
        )
    out += [
        f"Frame time at {w}×{h}, each frame waited for, no MSAA, median of {_frames_of(d)}; "
        "the mesh's path in brackets:",
        "",
    ]
    out += table(header, rows)
    s = d["summary"]
    r200 = d["meshes"]["200000"]
    msaa = r200.get("msaa8")
    upload = s.get("rotation_upload_ms") or {}
    out += [
        f"200k vertices: SH l=4 / plain = {sig(s['ratio_sh_l4_to_plain_200k'])}×"
        + _step_ratios(s, d["frames"])
        + (
            f"; with 8× MSAA plain {ms(msaa['plain']['median'])}, SH l=4 "
            f"{ms(msaa['sh_l4']['median'])}"
            if msaa
            else ""
        )
        + ". Rotating the light and uploading every uniform (best of 5 × 50): "
        + ", ".join(f"{sig(v)} ms at lmax {k}" for k, v in upload.items())
        + ".",
        "",
        "Log-log slopes vs vertices: "
        + ", ".join(
            f"{'plain' if k == 'plain' else 'SH l=' + k[4:]} {sig(v)}"
            for k, v in s["vertices_slope"].items()
        )
        + f"; vs lmax at 200k: {sig(s['lmax_slope_200k'])}.",
        "",
    ]
    return out + _charts(rel, ["render_frame_time.png", "render_scaling.png"])


def _app(d: dict, rel: str) -> list[str]:
    out = ["## The workbench — `shvis bench app`", "", *_machine(d)]
    rows = [
        [
            name,
            f"{s['vertices']:,}",
            f"{s['view_size'][0]}×{s['view_size'][1]}",
            ms(s["env_rotation_frame_s"]),
            ms(s["bare_frame_s"]),
            f"{sig(s['ratio'])}×",
        ]
        for name, s in d["scenes"].items()
    ]
    out += table(
        [
            f"scene (lmax {d['lmax']})",
            "vertices",
            "view",
            "env rotation, per frame",
            "bare render",
            "ratio",
        ],
        rows,
    )
    gaps = d.get("frame_gaps")
    if gaps:
        b = gaps["bake"]
        out += table(
            [
                f"frame gaps, {gaps['vertices']:,} vertices",
                "frames",
                "median",
                "p99",
                "max",
            ],
            [
                [
                    label,
                    g["frames"],
                    f"{sig(g['median_ms'])} ms",
                    f"{sig(g['p99_ms'])} ms",
                    f"{sig(g['max_ms'])} ms",
                ]
                for label, g in (
                    ("idle", gaps["idle"]),
                    (
                        f"during a bake (lmax {b['lmax']}, {b['rays']} {b['scheme']} rays, "
                        f"{b['threads']} of {b['cores']} cores, {secs(b['seconds'])})",
                        gaps["during_bake"],
                    ),
                )
            ],
        )
    return out + _charts(rel, ["app_frame_time.png", "app_frame_gaps.png"])


def _hybrid(d: dict, rel: str) -> list[str]:
    out = ["## Hybrid lighting — `shvis bench hybrid`", "", *_machine(d)]
    lights = ", ".join(f"{sig(x['radius_deg'])}°" for x in d["lights"])
    out += [
        f"The demo scene ({d['mesh_vertices']:,} vertices) under the built-in sun; "
        f"{d['vertices_sampled']} vertices against a reference summing every texel of the "
        f"{d['map'][1]}×{d['map'][0]} map with an Embree visibility ray each "
        f"({secs(d['reference_seconds'])}); extracted light(s) of radius {lights}, "
        f"{d['shadow_samples']} shadow rays each (all vertices: {secs(d['lights_seconds'])}).",
        "",
    ]
    rows = [
        [
            f"lmax {r['lmax']}, {r['rays']} rays",
            secs(r["bake_seconds"]),
            f"{pct(r['pure_sh']['mean'])} / {pct(r['pure_sh']['p99'])}",
            f"{pct(r['hybrid']['mean'])} / {pct(r['hybrid']['p99'])}",
        ]
        for r in d["bakes"]
    ]
    out += table(
        ["shadowed transfer", "bake", "pure SH: mean / p99", "1 light + residual SH: mean / p99"],
        rows,
    )
    out += _hybrid_real_maps(d["real_maps"]) + _hybrid_shadowed(d["shadowed"])
    return out + _charts(rel, ["hybrid_error.png", "hybrid_real_maps.png"])


def _hybrid_real_maps(d: dict) -> list[str]:
    out = [
        "",
        f"**Real maps.** {len(d['maps'])} public HDR maps (`shvis.bench.maps`), unshadowed "
        f"irradiance of {d['normals']} random normals against the sum over every texel, "
        "`|ΔE| / mean E` in luminance; the hybrid is `extract_lights` with its defaults "
        "(each light its own texels) plus the de-rung residual's SH, as displayed.",
        "",
    ]
    lmaxes = sorted(d["summary"], key=int)
    rows = [
        [
            "mean over the maps",
            *(
                f"{pct(d['summary'][l]['pure_sh']['mean'])} / "
                f"{pct(d['summary'][l]['hybrid']['mean'])}"
                for l in lmaxes
            ),
        ],
        [
            "worst map",
            *(
                f"{pct(d['summary'][l]['pure_sh']['worst'])} / "
                f"{pct(d['summary'][l]['hybrid']['worst'])}"
                for l in lmaxes
            ),
        ],
        [
            "hybrid worse than pure SH by at most",
            *(f"{d['summary'][l]['hybrid_worse_by_most'] * 100:+.2f} points" for l in lmaxes),
        ],
    ]
    out += table(["", *(f"lmax {l}: pure SH / hybrid" for l in lmaxes)], rows)
    out += ["", "<details><summary>per map</summary>", ""]
    out += table(
        ["map", "lights", *(f"lmax {l}: pure SH / hybrid" for l in lmaxes)],
        [
            [
                m["map"],
                str(m["lights"]),
                *(f"{pct(m['pure_sh'][l])} / {pct(m['hybrid'][l])}" for l in lmaxes),
            ]
            for m in d["maps"]
        ],
    )
    return [*out, "", "</details>"]


def _hybrid_shadowed(d: dict) -> list[str]:
    out = [
        "",
        f"**Shadowed, texel-sampled.** The demo scene ({d['mesh_vertices']:,} vertices, "
        f"{d['vertices_sampled']} sampled, shadowed transfer at lmax {d['lmax']}) against "
        f"the SH-free reference ({d['reference_rays']} rays, its noise taken out): a sun "
        "of 0.5° in a glow of growing width, then a real sunny map.",
        "",
    ]
    rows = [
        [
            f"{sig(r['glow_deg'])}° glow" if r["glow_deg"] else "no glow",
            f"{r['lights']} ({', '.join(map(str, r['shadow_rays']))} rays)",
            pct(r["pure_sh"]),
            pct(r["hybrid"]),
        ]
        for r in d["glow"]
    ]
    m = d["real_map"]
    rows.append(
        [
            f"`{m['map']}`",
            f"{m['lights']} ({', '.join(map(str, m['shadow_rays']))} rays)",
            pct(m["pure_sh"]),
            pct(m["hybrid"]),
        ]
    )
    return out + table(["map", "lights (shadow rays)", "pure SH", "hybrid"], rows)


def _model(row: dict) -> str:
    lights = f"{row['lights']} light(s) + SH" if row["lights"] else "pure SH"
    return f"{lights} lmax {row['lmax']}, {row['rays']} {row['scheme']} rays"


def _accuracy(d: dict, rel: str) -> list[str]:
    out = ["## Accuracy against time — `shvis bench accuracy`", "", *_machine(d)]
    out += [
        "Mean / p99 relative error of the shadowed irradiance against the SH-free MIS "
        "reference (its noise taken out), on a vertex subsample of the demo scene; cost = "
        "`shvis plan`'s counted seconds of the whole mesh (its bake + 900 frames + 30 turns "
        "of the light). *Direct* = the reference's own estimator at the bakes' "
        "ray counts (no SH; traced again whenever the light turns).",
        "",
    ]
    rows = []
    for name, sc in d["scenes"].items():
        cands = sc["candidates"]
        pure = min((c for c in cands if not c["lights"]), key=lambda c: c["mean"])
        hybrid = [c for c in cands if c["lights"]]
        best_h = min(hybrid, key=lambda c: c["mean"]) if hybrid else None
        direct = min(sc["direct"], key=lambda c: c["mean"])
        rows.append(
            [
                name,
                f"{sc['lights_found']} ({pct(sc['light_flux_fraction'])} of the flux)",
                f"{_model(pure)}: {pct(pure['mean'])} / {pct(pure['p99'])}",
                f"{_model(best_h)}: {pct(best_h['mean'])} / {pct(best_h['p99'])}"
                if best_h
                else "—",
                f"{direct['rays']} rays: {pct(direct['mean'])} / {pct(direct['p99'])}, "
                f"{secs(direct['cost'])}",
                f"{_model(sc['chosen'])} ({'meets' if sc['met'] else 'misses'} 1 %), "
                f"{pct(sc['chosen']['mean'])}, cost {secs(sc['chosen']['cost'])}; "
                f"planned in {secs(sc['plan_seconds'])}",
            ]
        )
    out += table(
        ["scene", "lights found", "best pure SH", "best hybrid", "best direct", "plan, tol 1 %"],
        rows,
    )
    un = d["unshadowed_sun_sky"]
    out += [
        "Unshadowed irradiance under the sun sky, 2000 normals against every texel:",
        "",
        *table(
            ["lmax", "pure SH: mean / p99", "hybrid: mean / p99"],
            [
                [
                    lmax,
                    f"{pct(r['pure_sh']['mean'])} / {pct(r['pure_sh']['p99'])}",
                    f"{pct(r['hybrid']['mean'])} / {pct(r['hybrid']['p99'])}",
                ]
                for lmax, r in un.items()
            ],
        ),
    ]
    f = d["frame"]
    out += [
        f"On a {f['vertices']:,}-vertex blob ({'×'.join(map(str, SIZE_OF_RENDER))} pixels, "
        f"camera turning): frame time pure SH lmax 4 {stats(f['pure_sh_l4'])}, hybrid lmax 2 + "
        f"{f['lights']} light(s) {stats(f['hybrid_l2'])} (min / median / max) — "
        f"**{sig(f['ratio_median'])}×** at the median. Turning the light in the object frame "
        f"retraces the lights' visibility ({f['shadow_samples']} rays per vertex and light): "
        f"{stats(f['visibility_retrace'])}. `shvis plan` at tol 1 % on this mesh: "
        f"{secs(f['plan_seconds'])}."
        + (
            f" The GPU alternative, VTK's shadow-map pass, on the same mesh with plain "
            f"shading: {stats(f['vtk_shadow_maps'])} per frame against "
            f"{stats(f['vtk_plain'])} without — paid on every frame, where the traced "
            "visibility is paid only when the light turns."
            if "vtk_shadow_maps" in f
            else ""
        ),
        "",
    ]
    if any("mitsuba" in sc for sc in d["scenes"].values()):
        out += _versus_mitsuba(d)
        return out + _charts(rel, ["accuracy_pareto.png", "accuracy_versus_mitsuba.png"])
    return out + _charts(rel, ["accuracy_pareto.png"])


def _break_even(solve: float, model: dict) -> str:
    """Pictures (lightings) from which shvis's bake + frames cost less than Mitsuba's solves."""
    bake, frame = model["bake_seconds"], model["frame"]["median"]
    if bake <= solve:
        return "1 (shvis first)"
    if frame >= solve:
        return "never"
    return f"{math.ceil(bake / (solve - frame)):,}"


def _versus_mitsuba(d: dict) -> list[str]:
    """The path tracer beside shvis: error, seconds to one picture, seconds per picture."""
    rows, checks = [], []
    for name, sc in d["scenes"].items():
        versus = sc.get("mitsuba")
        if not versus:
            continue
        checks.append(f"{name} {pct(versus['check_mean'])}")
        for p, m in zip(versus["points"], versus["matches"], strict=True):
            shvis = (
                [
                    _model(m),
                    f"{pct(m['mean'])} / {pct(m['vertex'])}",
                    secs(m["bake_seconds"]),
                    ms(m["frame"]["median"]),
                    f"{sig(p['cost'] / m['bake_seconds'])}×",
                    _break_even(p["cost"], m),
                ]
                if m
                else ["none as accurate", "—", "—", "—", "—", "—"]
            )
            rows.append(
                [
                    name,
                    p["spp"],
                    f"{pct(p['mean'])} / {pct(p['vertex'])}",
                    secs(p["cost"]),
                    *shvis,
                ]
            )
    return [
        "**Against a path tracer** (`--versus mitsuba`): Mitsuba 3's per-vertex irradiance "
        "(its own envmap sampling and cosine sampling, balance heuristic, its own ray tracer; "
        "spp = one sample of each, two rays) on the whole mesh, each solve timed, judged "
        "against the same reference on the same vertices (mean / vertex metric). Beside "
        "each, shvis's cheapest candidate at least as accurate (mean), baked for real on the "
        "whole mesh (seconds to its first picture) with its frame time once baked (each "
        "later picture, the light turned or the camera moved). *One picture*: Mitsuba's "
        "solve over shvis's bake (above 1: shvis is faster at one picture); *pictures to "
        "break even*: from how many lightings on shvis is cheaper. Mitsuba at "
        f"{d['scenes'][next(iter(d['scenes']))]['mitsuba']['check_spp']} spp against the "
        f"reference on the subsample: {', '.join(checks)} mean disagreement (both noisy).",
        "",
        *table(
            [
                "scene",
                "spp",
                "Mitsuba error",
                "Mitsuba solve",
                "shvis model",
                "shvis error",
                "shvis bake",
                "shvis frame",
                "one picture",
                "pictures to break even",
            ],
            rows,
        ),
    ]


def _scale(d: dict, rel: str) -> list[str]:
    out = ["## Baking on Dask workers — `shvis bench scale`", "", *_machine(d)]
    st = d["settings"]
    out += [
        f"A blob baked at lmax {st['lmax']}, {st['mode']}, {st['rays']} rays on a fresh "
        f"`LocalCluster` of W one-thread worker processes (the same result as the local "
        f"bake, bit for bit); W = 0 is the local bake on {d['cores']} threads. This machine "
        f"has {d['cores']} cores: beyond W = {d['cores']} the processes share them.",
        "",
    ]
    rows = [
        [f"{c['vertices']:,}", c["workers"] or "local", stats(c["seconds"], secs)]
        for c in d["cases"]
    ]
    out += table(["vertices", "workers", "min / median / max"], rows)
    m = d["model"]
    ext = ", ".join(f"{w} workers {secs(t)}" for w, t in m["extrapolated"].items())
    out += [
        f"Model `T = t0 + s V / min(W, cores)` fitted to the Dask cases: t0 = {secs(m['t0'])}, "
        f"s = {sig(m['seconds_per_vertex'] * 1e6)} µs per vertex on one core (largest "
        f"relative misfit {pct(m['fit_residual_max'])}). Extrapolated to "
        f"{m['extrapolated_vertices']:,} vertices on a cluster of such cores, one task "
        f"slot each (no network, no stragglers: a lower bound on the time): {ext}.",
        "",
    ]
    return out + _charts(rel, ["scale.png"])


def _memory(d: dict, rel: str) -> list[str]:
    out = ["## Memory of large bakes — `shvis bench memory`", "", *_machine(d)]
    out += [
        f"A generated ridged torus baked at lmax 4, shadowed, {d['rays']} rays on "
        f"{d['workers']} Dask worker processes and saved as `.vtp`, each case in a process "
        "of its own. *Own* is the client's peak anonymous memory (sampled `RssAnon`: the "
        "mesh and whatever else it holds itself) while building the mesh / baking / saving; "
        "*RSS* its kernel high-water mark (`VmHWM`), which also counts resident pages of the "
        "memory-mapped results; *worker*: the largest worker `VmHWM`.",
        "",
    ]

    def gb(x: float) -> str:
        return f"{sig(x / 1e9)} GB"

    rows = [
        [
            f"{c['vertices']:,}",
            "mapped" if c["memory_mapped"] else "in memory",
            gb(c["mesh_bytes"]),
            gb(c["result_bytes"]),
            " / ".join(gb(c["phase_peak_anon"][k]) for k in ("mesh", "bake", "save")),
            gb(c["client_peak_rss"]),
            gb(max(c["worker_peak_rss"])),
            f"{secs(c['seconds']['bake'])} / {secs(c['seconds']['save'])}",
        ]
        for c in d["cases"]
    ]
    out += table(
        [
            "vertices",
            "results",
            "mesh",
            "results size",
            "own: mesh / bake / save",
            "RSS",
            "worker",
            "bake / save",
        ],
        rows,
    )
    return out + _charts(rel, ["memory.png"])


def _step_ratios(summary: dict, frames: int) -> str:
    """How the 200k SH / plain ratio spreads over the frames rendered side by side."""
    steps = summary["ratio_sh_l4_to_plain_200k_steps"]
    lo, hi = steps["quartiles"]
    known_lo, known_hi = steps["median_95"]
    return (
        f", the median of the {frames} frame pairs rendered side by side (95 % interval of "
        f"that median {sig(known_lo)}× – {sig(known_hi)}×); quartiles of the pairs "
        f"{sig(lo)}× / {sig(hi)}×, min {sig(steps['min'])}×, max {sig(steps['max'])}×; "
        f"ratio of the medians {sig(summary['ratio_of_medians_sh_l4_to_plain_200k'])}×"
    )


def _frames_of(d: dict) -> str:
    """How many frames a render case's median is of, and how the cases were interleaved."""
    return f"{d['frames']} frames per case, the cases taking turns frame by frame"


def _keyframes(d: dict, rel: str) -> list[str]:
    out = ["## Keyframed transfer of a moving part — `shvis bench keyframes`", "", *_machine(d)]
    st = d["settings"]
    lo, hi = d["range_deg"]
    out += [
        f"The generated hinged box ({d['vertices']:,} vertices), its lid swinging over "
        f"{lo:g}–{hi:g}°, baked at lmax {st['lmax']}, {st['rays']} rays; at the "
        "angles half-way between keyframes the interpolated bake against a bake at that "
        "exact angle (mean |ΔE| / mean E under the sun sky). A keyframe equals the bake at "
        f"its pose bit for bit: {'yes' if d['keyframe_is_exact_bake'] else 'NO'}.",
        "",
    ]
    out += table(
        ["spacing", "keyframes", "mean error", "worst mid-angle"],
        [
            [f"{r['spacing_deg']:g}°", r["keyframes"], pct(r["mean"]), pct(r["max"])]
            for r in d["spacings"]
        ],
    )
    out += [
        "PCA of the 5° set (mean + k components per coefficient), error against all of it:",
        "",
        *table(
            ["components", "floats stored", "of the full set", "mean error"],
            [
                [
                    p["components"],
                    f"{p['floats']:,}",
                    pct(p["floats"] / p["raw_floats"]),
                    pct(p["mean"]),
                ]
                for p in d["pca_5deg"]
            ],
        ),  # fmt: skip
    ]
    return out + _charts(rel, ["keyframes.png"])


def _dynamic(d: dict, rel: str) -> list[str]:
    out = ["## Near lights — `shvis bench dynamic`", "", *_machine(d)]
    out += [
        f"A cavity blob ({d['vertices']:,} vertices, {d['sampled_vertices']} judged), baked "
        f"shadowed at lmax {d['lmax']}, lit by one sphere light of radius "
        f"{sig(d['light_radius_over_object'])} × the blob's bounding radius R at distance d from "
        "its origin. *Near field*: each method against the emitter's exact SH at every vertex "
        "(what the method approximates); *total*: against the SH-free ray-traced reference "
        "with visibility (the band limit's own error included).",
        "",
    ]
    names = list(d["rows"][0]["total"])
    rows = []
    for r in d["rows"]:
        rows.append(
            [f"{r['ratio']:g}"]
            + [
                f"{pct(r['near_field'][n])} / {pct(r['total'][n])}"
                if n != "per-vertex SH"
                else f"— / {pct(r['total'][n])}"
                for n in names
            ]
        )
    out += table(["d / R", *(f"{n}: near / total" for n in names)], rows)
    costs = ", ".join(f"{n} {ms(t)}" for n, t in d["per_frame_seconds_200k"].items())
    out += [f"CPU work per light move at 200k vertices: {costs}.", ""]
    if "neighbours" in d:
        out += _neighbours(d["neighbours"])
    return out + _charts(rel, ["dynamic.png"])


def _neighbours(nb: dict) -> list[str]:
    out = [
        "### Objects lighting each other",
        "",
        f"Per-frame cost of every object's cube map (ray-cast with Embree over the other "
        f"objects and a lamp, projected at lmax {nb['lmax']}, uniforms set on each SH actor; "
        f"blobs of {nb['vertices_each']:,} vertices), min / median / max of 7 updates:",
        "",
    ]
    sizes = sorted({c["face_size"] for c in nb["costs"]})
    counts = sorted({c["objects"] for c in nb["costs"]})
    cell = {(c["objects"], c["face_size"]): c["seconds"] for c in nb["costs"]}
    out += table(
        ["objects", *(f"{s}² faces" for s in sizes)],
        [[k, *(stats(cell[k, s], ms) for s in sizes)] for k in counts],
    )
    acc = ", ".join(
        f"{a['face_size']}²: {sig(a['facing'])} ({pct(abs(a['facing'] - a['exact']) / a['exact'])})"
        for a in nb["accuracy"]
    )
    out += [
        "Face size against the closed form: a black sphere at d / r = 2 beside a small one "
        f"under a uniform sky leaves the side facing it {sig(nb['accuracy'][0]['exact'])} of "
        f"its irradiance; the cube map gives {acc}.",
        "",
    ]
    return out


def _turn(d: dict, rel: str) -> list[str]:
    out = ["## Turning a hybrid mesh — `shvis bench turn`", "", *_machine(d)]
    out += [
        f"A blob of {d['vertices']:,} vertices under the sun sky, {d['lights']} light taken "
        f"out ({d['shadow_rays']} shadow rays per vertex) and the residual as SH; per turn, "
        "on the calling thread, render excluded (min / median / max). The progressive "
        f"cases are a drag of {d['drag_steps']} steps of {d['step_deg']:g}°, the background "
        "trace refining between the steps.",
        "",
    ]
    prog = d["progressive"]
    out += table(
        ["turn", "pure SH", "hybrid, traced at once", "hybrid, progressive"],
        [
            ["object (`set_rotation`)", stats(d["pure_sh"]["object"], ms),
             stats(d["traced_at_once"]["object"], ms), stats(prog["object"]["turn"], ms)],
            ["map (yaw, pitch)", stats(d["pure_sh"]["environment"], ms), "—",
             stats(prog["environment"]["turn"], ms)],
        ],
    )  # fmt: skip
    for which, p in prog.items():
        curve = p["after_turn"]
        late = [c for c in curve if c["seconds"] <= 0.5]
        at_half = late[-1] if late else curve[0]
        out += [
            f"After the last {which} turn: {curve[0]['max_grey']} grey levels off the full "
            f"trace at once (mean {sig(curve[0]['mean_grey'])}), {at_half['max_grey']} at "
            f"{ms(at_half['seconds'])}, exact after {ms(p['converged_seconds'])}.",
            "",
        ]
    return out + _charts(rel, ["turn.png"])


_SECTIONS: dict[str, Callable[[dict, str], list[str]]] = {
    "sh": _sh,
    "env": _env,
    "bake": _bake,
    "render": _render,
    "app": _app,
    "hybrid": _hybrid,
    "accuracy": _accuracy,
    "scale": _scale,
    "memory": _memory,
    "keyframes": _keyframes,
    "dynamic": _dynamic,
    "turn": _turn,
}


def build_report(results_dir: Path, report_path: Path) -> str:
    """The Markdown of the report at ``report_path`` from the JSON in ``results_dir``."""
    rel = Path(os.path.relpath(results_dir, report_path.parent)).as_posix()
    lines = [
        "# shvis benchmarks",
        "",
        f"<!-- Generated by `shvis bench report` from the JSON files in `{rel}/`; do not edit. -->",
        "",
        "Every number below is read from the suites' JSON files beside the charts; "
        "`shvis bench SUITE --out-dir "
        f"{rel}` re-measures one suite and `shvis bench report` rewrites this file.",
        "",
    ]
    for suite in SUITES:
        path = Path(results_dir) / f"{suite}.json"
        if not path.exists():
            lines += [f"## `shvis bench {suite}`", "", "Not run.", ""]
            continue
        lines += _SECTIONS[suite](json.loads(path.read_text()), rel)
    return "\n".join(lines).rstrip() + "\n"


class ReportWouldLoseSuites(ValueError):
    """The new report would say "Not run." where the report it replaces has numbers."""


def _measured_suites(report: str) -> set[str]:
    """The suites of a report's text that have a section with numbers (not "Not run.")."""
    sections = re.findall(r"^## .*?`shvis bench (\w+)`\n\n(.*?)$", report, re.M)
    return {suite for suite, first in sections if first != "Not run."}


def write_report(results_dir: Path, report_path: Path) -> Path:
    """Write :func:`build_report` to ``report_path`` atomically; returns the path.

    ``ReportWouldLoseSuites`` (nothing written) when a suite measured in the existing
    report has no JSON in ``results_dir``: a report is never replaced by an emptier one.
    """
    text = build_report(results_dir, report_path)
    old = report_path.read_text(encoding="utf-8") if report_path.exists() else ""
    lost = sorted(_measured_suites(old) - _measured_suites(text))
    if lost:
        raise ReportWouldLoseSuites(
            f"{report_path} has results for {', '.join(lost)} that {results_dir} has no JSON "
            f"for ({', '.join(s + '.json' for s in lost)}): not replaced. Give --out-dir the "
            "folder of the suites' JSON, or run those suites into it first"
        )
    with atomic_path(report_path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return report_path
