"""Loading and baking off the GUI thread, with progress, ETA and cancellation.

A :class:`BakeJob` runs in a ``QThread``: it reads the mesh file when given a loader
(a 200k-vertex file takes over a second to read and check), then
:func:`shvis.bake.bake_cached` into the cache folder. The bake traces with one thread
fewer than the machine has cores (at least one), so the view keeps a core and stays
interactive (Embree releases the GIL). Cancelling raises ``BakeCancelled`` inside the
bake: nothing is written and the model keeps its old result. What loading warned about
(:func:`shvis.mesh.io.warnings_of`; the loader is asked not to warn, since Python's
warning filters are process-wide) is collected in :attr:`BakeJob.warnings` and sent,
line by line, through :attr:`BakeJob.warned`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import asdict

import pyvista as pv
from PyQt5.QtCore import pyqtSignal

from shvis.app.task_job import TaskJob
from shvis.bake import bake_cached
from shvis.bake.baked import mesh_hash
from shvis.bake.cache import cache_path
from shvis.bake.settings import BakeSettings
from shvis.mesh.io import warnings_of


def gui_bake_threads() -> int:
    """Tracing threads for a bake the GUI waits on: all cores but one, at least one."""
    return max(1, (os.cpu_count() or 2) - 1)


class BakeJob(TaskJob):
    """One load-and-bake; signals carry the result or the reason it ended."""

    warned = pyqtSignal(str)

    def __init__(
        self,
        mesh: pv.PolyData | Callable[[], pv.PolyData],
        name: str,
        settings: BakeSettings,
        parent=None,
    ) -> None:
        super().__init__(self._load_and_bake, name, parent)
        self.mesh = mesh
        self.settings = settings
        self.warnings: list[str] = []
        self.stage = "load"  # then "bake": where a failure happened

    def _load_and_bake(self, progress, cancel) -> pv.PolyData:
        mesh = self.mesh() if callable(self.mesh) else self.mesh
        for line in warnings_of(mesh):
            self.warnings.append(line)
            self.warned.emit(line)
        self.stage = "bake"
        path = cache_path(self.name, mesh_hash(mesh), self.settings)
        baked, _ = bake_cached(
            mesh,
            path,
            progress=progress,
            cancel=cancel,
            threads=gui_bake_threads(),
            **asdict(self.settings),
        )
        return baked
