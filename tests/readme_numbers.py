"""Where every measured number in the README comes from: README phrase -> benchmark JSON.

Read by ``tests/test_readme_numbers.py``. Three kinds of entry:

* :class:`Quote` — a README phrase with ``{}`` where each number stands, the JSON file in
  ``docs/benchmarks/`` it is quoted from, and for each ``{}`` the value's path in that file
  (or a named function of the file for a derived value) and the formatter that writes it
  (the report's own ``sig``, ``pct``, ``ms``, ``secs`` where they fit). The number in the
  README must be exactly the formatted value.
* :class:`Machine` — a phrase quoting the ``machine`` block (CPU, cores, libraries): the
  value must be the same in *every* JSON file a :class:`Quote` cites; a library that no
  JSON records yet is compared with the installed version instead.
* :class:`Exempt` — a README phrase whose numbers are not measurements, with the reason
  (one of :data:`REASONS`); ``test-bound`` names the test that holds the claim.

Every phrase is whitespace-normalised and must occur exactly once in the README. Every
measured-looking number in the README (a number with a unit, an exponent ``^x``, or any
decimal; code and image links left out) must lie in a ``{}`` of a quote or in an exemption.
Bare integers (counts, labels) are not scanned, but quoted ones here are still checked.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from shvis.bench.report import ms, pct, secs, sig

#: What an exempted number is, when it is not a measurement.
REASONS = {
    "target": "a goal the measurement is held to (≤ 5 s), not the measurement",
    "setting": "a chosen parameter: a default, a threshold, a mesh or map size, a tol",
    "closed-form": "a value computed from a formula (limits, exact shares, ray counts)",
    "thesis": "the 2004 thesis' own figures, equations and guesses",
    "test-bound": "a claim a named test holds the code to",
    "name": "part of a name (a file-format version)",
    "unrecorded": "an observation no committed JSON records (listed as doubtful)",
}

#: A path into a JSON file: dotted keys, ``[3]`` for a list index, ``[key=value,...]`` for
#: the list element whose fields have those values (compared as ``str``), ``["a.b"]`` for a
#: key with dots. Or a function of the whole file, for a derived value.
Getter = str | Callable[[dict], Any]


@dataclass(frozen=True)
class Field:
    """One ``{}`` of a phrase: where its value is and how the README writes it."""

    get: Getter
    fmt: Callable[[Any], str]


@dataclass(frozen=True)
class Quote:
    """A README phrase quoting ``fields`` of ``docs/benchmarks/<source>``, in order."""

    phrase: str
    source: str
    fields: tuple[Field, ...]


@dataclass(frozen=True)
class Machine:
    """A README phrase quoting ``fields`` of the ``machine`` block of every cited JSON."""

    phrase: str
    fields: tuple[Field, ...]


@dataclass(frozen=True)
class Exempt:
    """A README phrase whose numbers are not measured; ``test`` is ``path::name``."""

    phrase: str
    reason: str
    test: str | None = None


_STEP = re.compile(r'\.?\["([^"]+)"\]|\.?\[(-?\d+)\]|\.?\[([^\]=]+=[^\]]*)\]|\.?([^.\[\]]+)')


def _fits(x: Any, want: dict[str, str]) -> bool:
    """``x`` is a dict whose fields ``want`` names have those values (as ``str``)."""
    return isinstance(x, dict) and all(str(x.get(k)) == v for k, v in want.items())


def resolve(data: Any, path: str) -> Any:
    """The value at ``path`` (see :data:`Getter`) in ``data``; ``KeyError`` naming the step.

    A ``[key=value,...]`` step on a list picks the one element with those fields; on a dict
    it checks the dict has them (a guard that the path means what the phrase says).
    """
    at = data
    for m in _STEP.finditer(path):
        quoted, index, select, key = m.groups()
        if index is not None:
            at = at[int(index)]
        elif select is not None:
            want = dict(c.split("=", 1) for c in select.split(","))
            if isinstance(at, dict):
                if not _fits(at, want):
                    raise KeyError(f"{path}: [{select}] does not hold here")
            else:
                found = [x for x in at if _fits(x, want)]
                if len(found) != 1:
                    raise KeyError(f"{path}: {len(found)} elements match [{select}]")
                at = found[0]
        else:
            at = at[quoted if quoted is not None else key]
    return at


def q(phrase: str, source: str, *fields: tuple[Getter, Callable[[Any], str]]) -> Quote:
    """A :class:`Quote` from ``(getter, formatter)`` pairs, one per ``{}``."""
    return Quote(phrase, source, tuple(Field(g, f) for g, f in fields))


def shvis_first_from_spp(d: dict) -> int:
    """The fewest Mitsuba spp from which shvis's matching bake is faster on every sky.

    The README's sentence names the sun sky's error there: checked to be points[3]'s.
    """
    skies = [sc["mitsuba"] for sc in d["scenes"].values()]
    spp = skies[0]["spp"]
    first = next(
        i for i in range(len(spp))
        if all(m is not None and m["bake_seconds"] < p["cost"]
               for v in skies for p, m in zip(v["points"][i:], v["matches"][i:], strict=True))
    )  # fmt: skip
    assert first == 3, first
    return spp[first]


# --- formatters (the report's where they fit; these for the README's other forms) ---


def pct3(fraction: float) -> str:
    """Per cent, 3 significant figures."""
    return pct(fraction, 3)


def ratio(x: float) -> str:
    """A ratio, 3 significant figures: ``0.764×``."""
    return f"{sig(x)}×"


def ms_value(milliseconds: float) -> str:
    """A value already in milliseconds: ``11.3 ms``."""
    return f"{sig(milliseconds)} ms"


def us(seconds: float) -> str:
    """Seconds as microseconds: ``56.6 µs``."""
    return f"{sig(seconds * 1e6)} µs"


def gb(n_bytes: float) -> str:
    """Bytes as (decimal) gigabytes, 3 significant figures."""
    return f"{sig(n_bytes / 1e9)} GB"


def sig2(x: float) -> str:
    """2 significant figures, no unit (RMS errors)."""
    return sig(x, 2)


def count(n: int) -> str:
    """An integer with thousands separators: ``199,811``."""
    return f"{int(n):,}"


def plain(x: Any) -> str:
    """As Python writes it, ``:g`` for floats (``2.5``, ``90``), versions as they are."""
    return f"{x:g}" if isinstance(x, float) else str(x)


def thousands(n: int) -> str:
    """A count in whole thousands, rounded down as the README says it: ``32k``."""
    return f"{int(n) // 1000}k"


def points(fraction: float) -> str:
    """A difference of fractions in per-cent points, signed: ``+0.00 points``."""
    return f"{fraction * 100:+.2f} points"


# --- derived values (named, so a failure says what was computed) ---


def scene_build_seconds(bake: dict) -> float:
    """Bare embreex less its tracing, medians, default threads (the report's figure)."""
    rows = bake["rates"]["rows"]
    row = next(r for r in rows if r["threads"] == bake["rates"]["default_threads"])
    return row["bare_seconds"]["median"] - row["trace_seconds"]["median"]


def peak_memory_2m_gb(bake: dict) -> str:
    """The 2M-vertex bake's peak RSS, MiB / 1024 as the report writes it."""
    return f"{sig(bake['memory_2m']['peak_rss_mb'] / 1024)} GB"


def real_map_count(hybrid: dict) -> int:
    return len(hybrid["real_maps"]["maps"])


def fewest_glow_rays(hybrid: dict) -> int:
    return min(min(r["shadow_rays"]) for r in hybrid["shadowed"]["glow"])


def most_glow_rays(hybrid: dict) -> int:
    return max(max(r["shadow_rays"]) for r in hybrid["shadowed"]["glow"])


def _best_pure_sh(accuracy: dict, scene: str) -> dict:
    """The pure-SH candidate with the lowest mean error (the report's "best pure SH")."""
    return min(
        (c for c in accuracy["scenes"][scene]["candidates"] if not c["lights"]),
        key=lambda c: c["mean"],
    )


def _best_direct(accuracy: dict, scene: str) -> dict:
    return min(accuracy["scenes"][scene]["direct"], key=lambda c: c["mean"])


def best_pure_sh_sun(field: str) -> Callable[[dict], Any]:
    def get(accuracy: dict) -> Any:
        return _best_pure_sh(accuracy, "sun sky")[field]

    get.__name__ = f"best_pure_sh_sun_{field}"
    return get


def best_pure_sh_night_mean(accuracy: dict) -> float:
    return _best_pure_sh(accuracy, "night")["mean"]


def best_direct_sun(field: str) -> Callable[[dict], Any]:
    def get(accuracy: dict) -> Any:
        return _best_direct(accuracy, "sun sky")[field]

    get.__name__ = f"best_direct_sun_{field}"
    return get


def worker_peak(case: str) -> Callable[[dict], float]:
    """The largest worker high-water mark of the memory case at path ``case``."""

    def get(memory: dict) -> float:
        return max(resolve(memory, f"{case}.worker_peak_rss"))

    get.__name__ = f"max({case}.worker_peak_rss)"
    return get


def largest_scale_mesh(scale: dict) -> int:
    """The vertex count of the largest mesh ``bench scale`` baked."""
    return max(c["vertices"] for c in scale["cases"])


def scale_best_seconds(workers: int) -> Callable[[dict], float]:
    """Best time of the largest mesh on ``workers`` Dask workers (0: the local bake)."""

    def get(scale: dict) -> float:
        n = largest_scale_mesh(scale)
        (case,) = (c for c in scale["cases"] if c["vertices"] == n and c["workers"] == workers)
        return case["seconds"]["min"]

    get.__name__ = f"cases[largest mesh, workers={workers}].seconds.min"
    return get


def cube_map_error(face_size: int) -> Callable[[dict], float]:
    """|facing − exact| / exact of the neighbours' cube map at ``face_size``² faces."""

    def get(dynamic: dict) -> float:
        a = next(a for a in dynamic["neighbours"]["accuracy"] if a["face_size"] == face_size)
        return abs(a["facing"] - a["exact"]) / a["exact"]

    get.__name__ = f"cube_map_error[{face_size}]"
    return get


def glibc(machine: dict) -> str:
    """The glibc version at the end of ``platform.platform()`` ("...-with-glibc2.36")."""
    return machine["platform"].rsplit("glibc", 1)[1]


def library(name: str) -> Callable[[dict], str | None]:
    def get(machine: dict) -> str | None:
        return machine.get("libraries", {}).get(name)

    get.__name__ = f"libraries.{name}"
    return get


# --- the map, in README order ---

B2 = "rates.rows[threads=2]"  # the default thread count's row of bake.json
B1 = "rates.rows[threads=1]"
ROBUST = "rates.robust_mode"
ENV8 = "time.{}.8[3]"  # lmax 8 at time.widths[3] (2048, quoted in the table's header)
R200 = 'meshes["200000"]'
MAPPED = "cases[-2][memory_mapped=True]"  # the largest mesh, results memory-mapped
IN_MEMORY = "cases[-1][memory_mapped=False]"  # the same mesh, results in memory


def _render_row(key: str) -> tuple[tuple[Getter, Callable[[Any], str]], ...]:
    t = f'meshes["{key}"].no_msaa'
    return (
        (f'meshes["{key}"].vertices', count),
        *((f"{t}.{k}.median", ms) for k in ("plain", "sh_l2", "sh_l4", "sh_l6", "sh_l10")),
    )


QUOTES: tuple[Quote, ...] = (
    # The two commands
    q("a generated blob of {} vertices", "hybrid.json", ("mesh_vertices", thousands)),
    # Near lights and mirrors
    q(
        "the single point is {} off the per-vertex SH at five blob radii and {} at twenty; "
        "radiance sampling with eight points {} and {} (near-field errors); distance "
        "weighting does *not* help there ({} vs {} at 1.5 radii)",
        "dynamic.json",
        ('rows[ratio=5.0].near_field["single point"]', pct),
        ('rows[ratio=20.0].near_field["single point"]', pct),
        ('rows[ratio=5.0].near_field["radiance sampling K=8"]', pct),
        ('rows[ratio=20.0].near_field["radiance sampling K=8"]', pct),
        ('rows[ratio=1.5].near_field["distance weighting"]', pct),
        ('rows[ratio=1.5].near_field["single point"]', pct),
    ),
    q(
        "({} even for exact per-vertex SH at lmax {})",
        "dynamic.json",
        ('rows[ratio=20.0].total["per-vertex SH"]', pct),
        ("lmax", plain),
    ),
    # Decisions
    q(
        "Embree traces the bake's rays in {} of the time and answers {} of {} of them",
        "bake.json",
        (f"{ROBUST}.fast_over_robust", pct),
        (f"{ROBUST}.rays_differing", count),
        (f"{ROBUST}.rays", count),
    ),
    # Benchmarks: baking
    q(
        "| bunny 10k | 5.00 s + 2.00 s (1,000) | {} | {} |",
        "bake.json",
        ("scaling.rows[target=10000,rays=256].seconds.min", secs),
        ("scaling.rows[target=10000,rays=1024].seconds.min", secs),
    ),
    q(
        "| beethoven 29k | 12.0 s + 50.0 s (10,000) | {} | — |",
        "bake.json",
        ("scaling.rows[target=29000,rays=256].seconds.min", secs),
    ),
    q(
        "| harley 68k | 70.0 s + 90.0 s (5,000) | {} | {} |",
        "bake.json",
        ("scaling.rows[target=68000,rays=256].seconds.min", secs),
        ("scaling.rows[target=68000,rays=1024].seconds.min", secs),
    ),
    q(
        "| VW Polo 198k | 317 s + 460 s (10,000) | **{}** | — |",
        "bake.json",
        ("scaling.rows[target=198000,rays=256].seconds.min", secs),
    ),
    q(
        "| 2M | — | {}, peak memory {} | — |",
        "bake.json",
        ("memory_2m.seconds", secs),
        (peak_memory_2m_gb, str),
    ),
    q(
        "The bake of {} vertices on the default {} threads takes **{} / {} / {}** "
        "(min / median / max of {};",
        "bake.json",
        ("rates.vertices", count),
        ("rates.default_threads", plain),
        (f"{B2}.bake_seconds.min", secs),
        (f"{B2}.bake_seconds.median", secs),
        (f"{B2}.bake_seconds.max", secs),
        ("rates.repeat", plain),
    ),
    q(
        "that is **{}** of the bare rate, best against best (pairs {} / {} / {};",
        "bake.json",
        (f"{B2}.fraction_of_bare", pct),
        (f"{B2}.pair_fractions[0]", pct),
        (f"{B2}.pair_fractions[1]", pct),
        (f"{B2}.pair_fractions[2]", pct),
    ),
    q("goal ≥ 90 %), {} on one thread.", "bake.json", (f"{B1}.fraction_of_bare", pct)),
    q(
        "the scene built before the clock, it is {}: building the Embree scene is a fixed "
        "cost ({} at this size)",
        "bake.json",
        (f"{B2}.fraction_of_tracing", pct),
        (scene_build_seconds, secs),
    ),
    q(
        "the robust mode takes {} / {} / {} to trace and the fast one {} / {} / {} ({} of "
        "the time), and the answers of {} of {} rays differ",
        "bake.json",
        *((f"{ROBUST}.robust_seconds.{k}", secs) for k in ("min", "median", "max")),
        *((f"{ROBUST}.fast_seconds.{k}", secs) for k in ("min", "median", "max")),
        (f"{ROBUST}.fast_over_robust", pct),
        (f"{ROBUST}.rays_differing", count),
        (f"{ROBUST}.rays", count),
    ),
    q(
        "Time ∝ vertices^{} and ∝ rays^{} (`bake_scaling.png`)",
        "bake.json",
        ("scaling.vertices_slope_256", sig),
        ("scaling.rays_slope", sig),
    ),
    q(
        "(AO RMS {} against {} at 256 rays",
        "bake.json",
        ("accuracy.schemes.fibonacci[rays=256].ao_rms", sig2),
        ("accuracy.schemes.stratified[rays=256].ao_rms", sig2),
    ),
    # Benchmarks: projection
    q("| {}×1024 | best of 3 |", "env.json", ("time.widths[3]", plain)),
    q("(default) | **{}** |", "env.json", (ENV8.format("separable"), ms)),
    q(
        "| the same, row product in float64 | {} |",
        "env.json",
        (ENV8.format("separable_float64"), ms),
    ),
    q("| dense texel × coefficient product | {} |", "env.json", (ENV8.format("dense"), ms)),
    q("(faces of 512²) | {} |", "env.json", (ENV8.format("cube"), ms)),
    q("| Monte Carlo, 16k samples | {} |", "env.json", (ENV8.format("montecarlo_16k"), ms)),
    q(
        "Five runs of the default: {} / {} / {} (min / median / max)",
        "env.json",
        *((f"time.goal.separable_stats_ms.{k}", ms_value) for k in ("min", "median", "max")),
    ),
    q(
        "the stronger baseline: {} median, {} the default.",
        "env.json",
        ("time.goal.dense_cached_stats_ms.median", ms_value),
        ("time.goal.speedup_vs_cached", ratio),
    ),
    q(
        "Time ∝ texels^{} and ∝ lmax^{} (`env_scaling.png`)",
        "env.json",
        ("scaling.texels_slope", sig),
        ("scaling.lmax_slope", sig),
    ),
    # Benchmarks: lights out of the map
    q(
        "the demo scene under the built-in sun, {} vertices against a reference",
        "hybrid.json",
        ("vertices_sampled", plain),
    ),
    *(
        q(
            f"| lmax {lmax}, {rays} rays | {{}} | {{}} / {{}} | **{{}} / {{}}** |",
            "hybrid.json",
            (f"bakes[lmax={lmax}].bake_seconds", secs),
            (f"bakes[lmax={lmax}].pure_sh.mean", pct),
            (f"bakes[lmax={lmax}].pure_sh.p99", pct),
            (f"bakes[lmax={lmax}].hybrid.mean", pct),
            (f"bakes[lmax={lmax}].hybrid.p99", pct),
        )
        for lmax, rays in ((2, 256), (4, 256), (8, 1024))
    ),
    q(
        "on {} public HDR maps from npm and Debian packages",
        "hybrid.json",
        (real_map_count, plain),
    ),
    q(
        "unshadowed irradiance of {} random normals against every texel, with the residual at "
        "lmax 2: pure SH is off by **{}** on average and {} on the worst map; the hybrid — "
        "each light its own texels — by **{}** on average and **{}** on the worst, and on no "
        "map worse than pure SH ({} at most; lmax 4: {} against **{}**, worst {}).",
        "hybrid.json",
        ("real_maps.normals", plain),
        ("real_maps.summary.2.pure_sh.mean", pct),
        ("real_maps.summary.2.pure_sh.worst", pct),
        ("real_maps.summary.2.hybrid.mean", pct),
        ("real_maps.summary.2.hybrid.worst", pct),
        ("real_maps.summary.2.hybrid_worse_by_most", points),
        ("real_maps.summary.4.pure_sh.mean", pct),
        ("real_maps.summary.4.hybrid.mean", pct),
        ("real_maps.summary.4.hybrid.worst", pct),
    ),
    q(
        "sun the hybrid is {} off (pure SH {}), and as a glow around it widens to {}°, {}°, "
        "{}° and {}° it stays at {}, {}, {} and {} (its rays following the spread: {} to {}); "
        "under Blender's real sunrise map **{}** (pure SH {}).",
        "hybrid.json",
        ("shadowed.glow[glow_deg=0.0].hybrid", pct),
        ("shadowed.glow[glow_deg=0.0].pure_sh", pct),
        *((f"shadowed.glow[{i}].glow_deg", sig) for i in (1, 2, 3, 4)),
        *((f"shadowed.glow[{i}].hybrid", pct) for i in (1, 2, 3, 4)),
        (fewest_glow_rays, plain),
        (most_glow_rays, plain),
        ("shadowed.real_map[map=blender-sunrise].hybrid", pct),
        ("shadowed.real_map[map=blender-sunrise].pure_sh", pct),
    ),
    # Benchmarks: accuracy against time
    q(
        "takes **{} light + SH lmax {}, {} Fibonacci rays: {} mean** at a counted cost of {}, "
        "where the best pure SH (lmax {}, {} rays) stays at {} / {} (mean / p99) and the "
        "direct MIS estimator at {} rays (no SH, retraced per light change) at {}.",
        "accuracy.json",
        ('scenes["sun sky"].chosen.lights', plain),
        ('scenes["sun sky"].chosen.lmax', plain),
        ('scenes["sun sky"].chosen.rays', plain),
        ('scenes["sun sky"].chosen.mean', pct),
        ('scenes["sun sky"].chosen.cost', secs),
        (best_pure_sh_sun("lmax"), plain),
        (best_pure_sh_sun("rays"), plain),
        (best_pure_sh_sun("mean"), pct),
        (best_pure_sh_sun("p99"), pct),
        (best_direct_sun("rays"), plain),
        (best_direct_sun("mean"), pct),
    ),
    q(
        "Overcast: nothing is extracted, pure SH lmax {} at {} rays meets it ({}).",
        "accuracy.json",
        ("scenes.overcast.chosen.lmax", plain),
        ("scenes.overcast.chosen.rays", plain),
        ("scenes.overcast.chosen.mean", pct),
    ),
    q(
        "the eight lights carry {} of the flux, and one light holding every lamp's texels + "
        "SH lmax {} at {} rays meets it ({}; pure SH: {}).",
        "accuracy.json",
        ("scenes.night.light_flux_fraction", pct),
        ("scenes.night.chosen.lmax", plain),
        ("scenes.night.chosen.rays", plain),
        ("scenes.night.chosen.mean", pct),
        (best_pure_sh_night_mean, pct),
    ),
    q(
        "on {} vertices the hybrid at lmax 2 renders at **{}** the frame time of pure SH lmax "
        "4 ({} vs {} median,",
        "accuracy.json",
        ("frame.vertices", count),
        ("frame.ratio_median", ratio),
        ("frame.hybrid_l2.median", ms),
        ("frame.pure_sh_l4.median", ms),
    ),
    q(
        "retraces its shadows in {} ({} rays per vertex), where VTK's own shadow-map pass "
        "would cost every frame: {} against {} without it, plain shading on the same mesh. "
        "`shvis plan` on that mesh takes {}.",
        "accuracy.json",
        ("frame.visibility_retrace.median", ms),
        ("frame.shadow_samples", plain),
        ("frame.vtk_shadow_maps.median", ms),
        ("frame.vtk_plain.median", ms),
        ("frame.plan_seconds", secs),
    ),
    q(
        "Mitsuba at {} spp and the reference agree to {} (sun sky), {} (overcast) and {} "
        "(night), the two estimates' noise included.",
        "accuracy.json",
        ('scenes["sun sky"].mitsuba.check_spp', plain),
        ('scenes["sun sky"].mitsuba.check_mean', pct),
        ("scenes.overcast.mitsuba.check_mean", pct),
        ("scenes.night.mitsuba.check_mean", pct),
    ),
    q(
        "under the sun sky at {} spp ({} mean error) its solve takes {} where shvis's cheapest "
        "model ({}) bakes in {}.",
        "accuracy.json",
        ('scenes["sun sky"].mitsuba.points[0].spp', plain),
        ('scenes["sun sky"].mitsuba.points[0].mean', pct),
        ('scenes["sun sky"].mitsuba.points[0].cost', secs),
        ('scenes["sun sky"].mitsuba.matches[0].mean', pct),
        ('scenes["sun sky"].mitsuba.matches[0].bake_seconds', secs),
    ),
    q(
        "From {} spp on ({} under the sun sky) shvis is faster at the first picture on all "
        "three skies",
        "accuracy.json",
        (shvis_first_from_spp, plain),
        ('scenes["sun sky"].mitsuba.points[3].mean', pct),
    ),
    q(
        "Mitsuba at {} spp reaches {} in {}, where {} light + SH lmax {} at {} rays ({}) bakes "
        "in {} and then draws every later picture",
        "accuracy.json",
        ('scenes["sun sky"].mitsuba.points[6].spp', plain),
        ('scenes["sun sky"].mitsuba.points[6].mean', pct),
        ('scenes["sun sky"].mitsuba.points[6].cost', secs),
        ('scenes["sun sky"].mitsuba.matches[6].lights', plain),
        ('scenes["sun sky"].mitsuba.matches[6].lmax', plain),
        ('scenes["sun sky"].mitsuba.matches[6].rays', plain),
        ('scenes["sun sky"].mitsuba.matches[6].mean', pct),
        ('scenes["sun sky"].mitsuba.matches[6].bake_seconds', secs),
    ),
    q(
        "the camera moved — in {}, which a path tracer solves again. Overcast, Mitsuba at {} "
        "spp reaches {} in {}, pure SH lmax {} ({}) bakes in {}.",
        "accuracy.json",
        ('scenes["sun sky"].mitsuba.matches[6].frame.median', ms),
        ("scenes.overcast.mitsuba.points[6].spp", plain),
        ("scenes.overcast.mitsuba.points[6].mean", pct),
        ("scenes.overcast.mitsuba.points[6].cost", secs),
        ("scenes.overcast.mitsuba.matches[6].lmax", plain),
        ("scenes.overcast.mitsuba.matches[6].mean", pct),
        ("scenes.overcast.mitsuba.matches[6].bake_seconds", secs),
    ),
    # Benchmarks: Dask
    q(
        "(`shvis bench scale`): {} vertices, {} rays: the local bake on {} threads {}, on "
        "1 / 2 / 4 worker processes {} / {} / {} (best of 2)",
        "scale.json",
        (largest_scale_mesh, count),
        ("settings.rays", plain),
        ("cores", plain),
        *((scale_best_seconds(w), secs) for w in (0, 1, 2, 4)),
    ),
    q(
        "(t0 = {}, s = {} per vertex and core) puts {} vertices at {} on 8 such cores and {} on 32",
        "scale.json",
        ("model.t0", secs),
        ("model.seconds_per_vertex", us),
        ("model.extrapolated_vertices", count),
        ("model.extrapolated.8", secs),
        ("model.extrapolated.32", secs),
    ),
    # Benchmarks: memory
    q(
        "a generated {}-vertex torus, {} rays, lmax 4, {} Dask workers",
        "memory.json",
        (f"{MAPPED}.vertices", count),
        ("rays", plain),
        ("workers", plain),
    ),
    q(
        "the client holds {} of its own while baking and {} while saving — the mesh itself "
        "is {}, the results {} — against {} and {} with the results in memory (peak RSS {} "
        "against {}); each worker peaks at {} (the mesh and its Embree scene). From {} to {} "
        "vertices the baking peak grows from {} to {},",
        "memory.json",
        (f"{MAPPED}.phase_peak_anon.bake", gb),
        (f"{MAPPED}.phase_peak_anon.save", gb),
        (f"{MAPPED}.mesh_bytes", gb),
        (f"{MAPPED}.result_bytes", gb),
        (f"{IN_MEMORY}.phase_peak_anon.bake", gb),
        (f"{IN_MEMORY}.phase_peak_anon.save", gb),
        (f"{MAPPED}.client_peak_rss", gb),
        (f"{IN_MEMORY}.client_peak_rss", gb),
        (worker_peak(MAPPED), gb),
        ("cases[0].vertices", count),
        (f"{MAPPED}.vertices", count),
        ("cases[0].phase_peak_anon.bake", gb),
        (f"{MAPPED}.phase_peak_anon.bake", gb),
    ),
    # Benchmarks: objects lighting each other
    q(
        "(`shvis bench dynamic`, blobs of {} vertices, lmax {}, with a lamp): every object's "
        "cube map, projection and uniforms per frame take {} for three objects at 16² faces "
        "(median; {} at 32², {} at 8²) and {} for four at 16². The face size against the "
        "closed form (a black sphere at d / r = 2): {} off at 8², {} at 16², {} at 32².",
        "dynamic.json",
        ("neighbours.vertices_each", count),
        ("neighbours.lmax", plain),
        ("neighbours.costs[objects=3,face_size=16].seconds.median", ms),
        ("neighbours.costs[objects=3,face_size=32].seconds.median", ms),
        ("neighbours.costs[objects=3,face_size=8].seconds.median", ms),
        ("neighbours.costs[objects=4,face_size=16].seconds.median", ms),
        (cube_map_error(8), pct),
        (cube_map_error(16), pct),
        (cube_map_error(32), pct),
    ),
    # Benchmarks: keyframes
    q(
        "a hinged lid swinging {}–{}°, {} rays): at the angles half-way between keyframes the "
        "interpolated bake is {} / {} / {} / {} off a bake at the exact angle for {}° / {}° / "
        "{}° / {}° spacing (worst mid-angle at {}°: {};",
        "keyframes.json",
        ("range_deg[0]", plain),
        ("range_deg[1]", plain),
        ("settings.rays", plain),
        *((f"spacings[{i}].mean", pct) for i in (0, 1, 2, 4)),
        *((f"spacings[{i}].spacing_deg", plain) for i in (0, 1, 2, 4)),
        ("spacings[1].spacing_deg", plain),
        ("spacings[1].max", pct),
    ),
    q("guess is about {}.", "keyframes.json", ("spacings[spacing_deg=5.0].mean", pct)),
    q(
        "set needs 12 of {} components for {}:",
        "keyframes.json",
        ("pca_5deg[-1].components", plain),
        ("pca_5deg[components=12].mean", pct),
    ),
    # Benchmarks: rendering
    q(
        "(`shvis bench render`), {}×{} offscreen, each frame waited for, median of {} frames",
        "render.json",
        ("size[0]", plain),
        ("size[1]", plain),
        ("frames", plain),
    ),
    q(
        "| SH l=10 (texture) | |---|---|---|---|---|---| "
        "| {} | {} | {} | {} | {} | {} | | {} | {} | {} | **{}** | {} | {} | "
        "| {} | {} | {} | {} | {} | {} |",
        "render.json",
        *_render_row("20000"),
        *_render_row("200000"),
        *_render_row("1000000"),
    ),
    q(
        "At {} vertices SH l=4 costs **{}** plain PyVista without multisampling: the median "
        "of the {} frame pairs rendered side by side, known to {} – {} (95 % interval of the "
        "median, from order statistics); the pairs' quartiles are {} / {} (min {}, max {}) "
        "and the ratio of the two medians is {}.",
        "render.json",
        (f"{R200}.vertices", count),
        ("summary.ratio_sh_l4_to_plain_200k", ratio),
        ("frames", plain),
        ("summary.ratio_sh_l4_to_plain_200k_steps.median_95[0]", ratio),
        ("summary.ratio_sh_l4_to_plain_200k_steps.median_95[1]", ratio),
        ("summary.ratio_sh_l4_to_plain_200k_steps.quartiles[0]", ratio),
        ("summary.ratio_sh_l4_to_plain_200k_steps.quartiles[1]", ratio),
        ("summary.ratio_sh_l4_to_plain_200k_steps.min", ratio),
        ("summary.ratio_sh_l4_to_plain_200k_steps.max", ratio),
        ("summary.ratio_of_medians_sh_l4_to_plain_200k", ratio),
    ),
    q(
        "MSAA SH costs {} against {}.",
        "render.json",
        (f"{R200}.msaa8.sh_l4.median", ms),
        (f"{R200}.msaa8.plain.median", ms),
    ),
    q(
        "Turning the light and uploading every uniform: {} at lmax 4, {} at lmax 10. Frame "
        "time ∝ vertices^{} at l=4 (plain: {};",
        "render.json",
        ("summary.rotation_upload_ms.4", ms_value),
        ("summary.rotation_upload_ms.10", ms_value),
        ("summary.vertices_slope.sh_l4", sig),
        ("summary.vertices_slope.plain", sig),
    ),
    # Benchmarks: the workbench
    q(
        "(`shvis bench app`, Xvfb + llvmpipe, a {}×{} view): rotating the environment at "
        "lmax {} takes {} per frame on the demo scene ({} vertices) and {} on {} vertices, "
        "against {} and {} for a bare `QtInteractor` with plain shading ({} and {}). A "
        "camera drag's frame gaps: median {} idle; while a {}-vertex mesh bakes in the "
        "background on {} of {} cores, median {}, p99 {}, longest {}.",
        "app.json",
        ("scenes.demo.view_size[0]", plain),
        ("scenes.demo.view_size[1]", plain),
        ("lmax", plain),
        ("scenes.demo.env_rotation_frame_s", ms),
        ("scenes.demo.vertices", count),
        ("scenes.blob_200k.env_rotation_frame_s", ms),
        ("scenes.blob_200k.vertices", count),
        ("scenes.demo.bare_frame_s", ms),
        ("scenes.blob_200k.bare_frame_s", ms),
        ("scenes.demo.ratio", ratio),
        ("scenes.blob_200k.ratio", ratio),
        ("frame_gaps.idle.median_ms", ms_value),
        ("frame_gaps.vertices", count),
        ("frame_gaps.bake.threads", plain),
        ("frame_gaps.bake.cores", plain),
        ("frame_gaps.during_bake.median_ms", ms_value),
        ("frame_gaps.during_bake.p99_ms", ms_value),
        ("frame_gaps.during_bake.max_ms", ms_value),
    ),
    # Known limits
    q(
        "holding the interpreter lock ({} of a 200k-vertex bake's {}, *Benchmarks*)",
        "bake.json",
        (scene_build_seconds, secs),
        (f"{B2}.bake_seconds.min", secs),
    ),
)

MACHINE: tuple[Machine, ...] = (
    Machine(
        "This machine: a shared {}-core {} VM",
        (Field("cpus", plain), Field("cpu", str)),
    ),
    Machine("stuck in glibc {}'s", (Field(glibc, str),)),
    Machine("with pyvistaqt {} `QtInteractor`s", (Field(library("pyvistaqt"), str),)),
    Machine("sphericart {} is **wrong by O(1)", (Field(library("sphericart"), str),)),
    Machine("* sphericart {} is wrong from l ≈ 90", (Field(library("sphericart"), str),)),
)

T_LIGHTS = "tests/lighting/test_lights.py"
T_NEIGHBOURS = "tests/shading/test_neighbours.py"
T_NOISE = "tests/accuracy/test_noise.py"

EXEMPT: tuple[Exempt, ...] = (
    Exempt("threshold 10× the median luminance", "setting"),
    Exempt("regions under 0.5 % of the flux left in the map", "setting"),
    Exempt("grouped into lobes of at most 1.5°", "setting"),
    Exempt("Under a 2° sun on a constant sky", "setting"),
    Exempt(
        "give the unshadowed irradiance to 0.5 % where lmax-2 SH alone is more than ten times",
        "test-bound",
        f"{T_LIGHTS}::test_lights_plus_residual_sh_give_the_brute_force_irradiance",
    ),
    Exempt("prints the cheapest that meets 2 %", "setting"),
    Exempt(
        '"29.2 % of directions ring negative at lmax 2',
        "test-bound",
        f"{T_LIGHTS}::test_a_delta_sun_rings_on_the_closed_form_share_of_directions",
    ),
    Exempt("whose closed form is 29.06 %", "closed-form"),
    Exempt("16 rays for a light no wider than 3°", "setting"),
    Exempt("texels ≤ 8192 ×", "closed-form"),
    Exempt("| 134M texels |", "closed-form"),
    Exempt("float32 ≤ 2 GB | 200k vertices: lmax ≤ 50 |", "closed-form"),
    Exempt("VRML 2.0, PLY, OBJ", "name"),
    Exempt("log-average mapped to middle grey 0.18", "setting"),
    Exempt("Narrower than 1400 px", "setting"),
    Exempt("The window takes at most 90 % of the screen's", "setting"),
    Exempt("Thesis eq. 1.13", "thesis"),
    Exempt("R = Rx(+90°)", "setting"),
    Exempt("(+Z turned 180°)", "setting"),
    Exempt("floored at 5 % of the mean", "setting"),
    Exempt("the top of the p99's 95 % interval", "setting"),
    Exempt("with `--p99` 1024 vertices are judged", "setting"),
    Exempt("(default 1 %, `mean`;", "setting"),
    Exempt("does this by itself from 1M vertices", "setting"),
    Exempt("the thesis' way (3.2.2)", "thesis"),
    Exempt("at 1.5 radii", "setting"),
    Exempt(
        "(a test: 0.58 vs 4.1 relative error at d = 2 r)",
        "test-bound",
        "tests/lighting/test_local_lights.py::"
        "test_distance_weighting_and_radiance_sampling_approach_the_truth_as_the_light_goes_far",
    ),
    Exempt(
        "matches Lambert's formula to 3 % at 128² faces; its edges along the texel grid "
        "alias to 7 % at 32²",
        "test-bound",
        f"{T_NEIGHBOURS}::test_a_window_in_view_adds_what_lamberts_formula_says",
    ),
    Exempt("(thesis 3.2, [SKS02])", "thesis"),
    Exempt("cost more on llvmpipe than 1.5k rays", "closed-form"),
    Exempt(
        "(the closed form, within 0.6 %)",
        "test-bound",
        f"{T_NEIGHBOURS}::test_a_black_sphere_takes_its_cap_out_of_the_sky",
    ),
    Exempt("a grey neighbour's radiance (0.3)", "setting"),
    Exempt("measures the thesis' unmeasured 5° guess", "thesis"),
    Exempt("(eq. 1.14)", "thesis"),
    Exempt("its timings vary by about ±10 % from run to run", "unrecorded"),
    Exempt("| bunny 10k | 5.00 s + 2.00 s (1,000) |", "thesis"),
    Exempt("| beethoven 29k | 12.0 s + 50.0 s (10,000) |", "thesis"),
    Exempt("| harley 68k | 70.0 s + 90.0 s (5,000) |", "thesis"),
    Exempt("| VW Polo 198k | 317 s + 460 s (10,000) |", "thesis"),
    Exempt("| 2M | — |", "setting"),
    Exempt("goal ≤ 5 s", "target"),
    Exempt("goal ≥ 90 %", "target"),
    Exempt("| Monte Carlo, 16k samples |", "setting"),
    Exempt("the 20 ms goal holds", "target"),
    Exempt("under a 0.5° sun", "setting"),
    Exempt("Under the sun sky the plan at 1 % takes", "setting"),
    Exempt("(95 % interval of the median", "setting"),
    Exempt("With 8× MSAA", "setting"),
    Exempt("The thesis' 5° guess", "thesis"),
    Exempt("PCA of the 5° set", "setting"),
    Exempt("At 200k vertices lmax 4 the SH frame", "setting"),
    Exempt("and at 1M vertices it is no longer cheaper", "setting"),
    Exempt("a 200k-vertex bake's", "setting"),
    Exempt("a visible pause per step on 200k-vertex meshes", "setting"),
    Exempt("preparing a 10M-vertex *file*", "setting"),
    Exempt("needs ~10 GB, several times the mesh", "unrecorded"),
    Exempt(
        "within 1.3× of a 16k-ray truth",
        "test-bound",
        f"{T_NOISE}::test_the_mean_error_below_the_noise_is_within_1_3x_of_a_high_ray_truth",
    ),
    Exempt("one binary glTF 2.0 file", "name"),
    Exempt("served from 127.0.0.1", "setting"),
    Exempt("offers lmax up to 2000 and 1 … 2^20 rays", "setting"),
    Exempt(
        "so each plot keeps\nover 150 px of height",
        "test-bound",
        "tests/app/test_small_screen.py::test_every_toolbar_control_is_visible_at_1280x720",
    ),
    Exempt("it listens on 127.0.0.1 only", "setting"),
)
