"""shvis: a workbench for spherical-harmonics (SH) lighting.

Layers, each importing only the ones below it (import-linter contracts in
``pyproject.toml``; ``docs/architecture.md`` draws them): ``shvis.sh`` (numpy math) →
``shvis.lighting`` (environments, lights) → ``shvis.mesh`` (meshes, rays) → ``shvis.bake``
(transfer, AO, the baked-mesh type) → ``shvis.shading`` (what a picture shows) →
``shvis.accuracy`` (reference, errors, plan) → ``shvis.render`` (VTK/OpenGL) →
``shvis.app`` (Qt) → ``shvis.bench`` → ``shvis.cli``. Conventions live in
:mod:`shvis.sh.conventions` and ``docs/conventions.md``.

The small public namespace -- ``shvis.load_mesh``, ``shvis.bake``, ``shvis.plan``,
``shvis.Plan``, ``shvis.Environment``, ``shvis.show`` (a notebook's picture of the scene,
:mod:`shvis.web.notebook`) -- resolves on first use (PEP 562), so that ``import shvis.sh``
stays free of VTK and quick to start.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_PUBLIC = {
    "load_mesh": "shvis.mesh.io",
    "plan": "shvis.accuracy.plan",
    "Plan": "shvis.accuracy.plan",
    "Environment": "shvis.lighting.environment",
    "show": "shvis.web.notebook",
}
__all__ = ["Environment", "Plan", "load_mesh", "plan", "show"]


def __getattr__(name: str):
    """The public names above, imported on first use (start-up speed, not a cycle)."""
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'shvis' has no attribute {name!r}")
