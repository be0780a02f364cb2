"""Timing, JSON and chart helpers shared by the benchmark suites."""

from __future__ import annotations

import importlib.metadata
import json
import os
import platform
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from scipy.stats import binom

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first

from shvis.io_utils import atomic_path  # noqa: E402


def best_time(fn: Callable[[], Any], repeat: int = 5, number: int = 1) -> float:
    """Best wall-clock seconds per call of ``fn`` over ``repeat`` rounds of ``number`` calls."""
    fn()  # warm up: allocations, caches, lazy imports
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


#: Libraries whose versions decide the numbers (and those the README names: sphericart's
#: failure above l = 85, pyvistaqt's teardown crash).
LIBRARIES = (
    "numpy", "scipy", "vtk", "pyvista", "embreex", "OpenEXR", "PyQt5", "matplotlib", "distributed",
    "sphericart", "pyvistaqt",
)  # fmt: skip


def min_median_max(values: list[float]) -> dict[str, float]:
    """``{"min", "median", "max"}`` of measured values (seconds, ratios)."""
    return {"min": min(values), "median": statistics.median(values), "max": max(values)}


def median_interval(values: list[float], level: float = 0.95) -> tuple[float, float]:
    """Distribution-free ``level`` confidence interval of the median of ``values``.

    Order statistics ``x_(j)`` and ``x_(n+1-j)`` (1-based), ``j`` the largest rank with
    ``P(Binomial(n, 1/2) < j) <= (1 - level) / 2``: no assumption on how the values spread
    (frame times on a shared machine are far from normal). Needs at least 6 values at 95 %.
    """
    x = np.sort(np.asarray(values, dtype=np.float64))
    j = int(binom.ppf((1.0 - level) / 2.0, len(x), 0.5))  # cdf(j - 1) < (1 - level) / 2
    if j < 1:
        raise ValueError(f"{len(x)} values are too few for a {level:.0%} interval of the median")
    return float(x[j - 1]), float(x[len(x) - j])


def time_stats(fn: Callable[[], Any], repeat: int = 3, warmup: bool = True) -> dict[str, float]:
    """Seconds per call of ``fn`` over ``repeat`` runs: min, median, max.

    A warm-up call comes first unless ``warmup`` is False.
    """
    if warmup:
        fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min_median_max(times)


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


#: Tracked folders a benchmark run writes (not counted when telling a dirty checkout).
OUTPUT_PATHS = ("docs/benchmarks", "docs/benchmarks.md", "bench/results")


#: The checkout the benchmarks measure: the one this package is installed from.
CHECKOUT = Path(__file__).resolve().parents[2]


def git_commit(root: Path | None = None) -> str:
    """The commit of the checkout at ``root`` (default :data:`CHECKOUT`).

    ``+dirty`` is appended when tracked files other than :data:`OUTPUT_PATHS` have
    uncommitted changes; "unknown" outside a git checkout.
    """
    root = Path(root or CHECKOUT)
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
        )
        dirty = subprocess.run(
            # the committed benchmark outputs are what a bench run rewrites: not code
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--", "."]
            + [f":!{path}" for path in OUTPUT_PATHS],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if head.returncode != 0:
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def machine_info() -> dict[str, Any]:
    """What the numbers were measured on: CPU, cores, Python and library versions, commit."""
    versions = {}
    for name in LIBRARIES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "libraries": versions,
        "commit": git_commit(),
        "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
        # how busy the machine was when the run started (1, 5, 15 minutes): timings taken
        # beside other work read slower, ratios measured side by side much less so
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def write_json(path: Path, data: dict[str, Any]) -> Path:
    """Write ``data`` (plus machine info) as indented JSON, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps({"machine": machine_info(), **data}, indent=2, default=float))
    return path


def loglog_slope(x, y) -> float:
    """Least-squares slope of log y against log x: how cost grows (1 = linear)."""
    return float(np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)[0])


def loglog_panel(ax, x, y, label: str, xlabel: str, ylabel: str, title: str, style="o-") -> None:
    """One log-log curve with its legend entry and the axes' labels."""
    ax.loglog(x, y, style, label=label)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    ax.legend(fontsize=8)


def save_figure(fig: plt.Figure, path: Path) -> Path:
    """Save a matplotlib figure as PNG, atomically, and close it."""
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path


def new_figure(ncols: int = 1, width: float = 5.5, height: float = 4.2):
    """A figure with ``ncols`` axes side by side."""
    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), squeeze=False)
    return fig, list(axes[0])
