"""Timing, JSON and chart helpers shared by the benchmark suites."""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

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


def machine_info() -> dict[str, Any]:
    """What the numbers were measured on."""
    return {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }


def write_json(path: Path, data: dict[str, Any]) -> Path:
    """Write ``data`` (plus machine info) as indented JSON, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps({"machine": machine_info(), **data}, indent=2, default=float))
    return path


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
