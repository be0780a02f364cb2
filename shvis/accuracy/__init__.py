"""``shvis.accuracy``: judging a model -- the ray-traced reference, errors, curves, the plan.

:func:`~shvis.accuracy.reference.reference_irradiance` traces shadowed irradiance per
vertex with no SH (the oracle; mean and standard error per vertex),
:mod:`~shvis.accuracy.error` measures a model against it (relative error, reference noise
taken out by :mod:`~shvis.accuracy.noise`; :func:`~shvis.accuracy.refine.refine_reference`
traces more rays where the noise hides the error), :mod:`~shvis.accuracy.curves` charts
error against lmax and :func:`~shvis.accuracy.plan.plan` picks the cheapest model that
meets a tolerance.
:mod:`~shvis.accuracy.metric` names the metrics. Nothing here touches OpenGL or Qt.
"""

from __future__ import annotations

import importlib

_PUBLIC = {
    "Placement": "shvis.accuracy.reference",
    "Plan": "shvis.accuracy.plan",
    "ReferenceIrradiance": "shvis.accuracy.reference",
    "placed_references": "shvis.accuracy.reference",
    "plan": "shvis.accuracy.plan",
    "reference_irradiance": "shvis.accuracy.reference",
    "refine_reference": "shvis.accuracy.refine",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    """The names above, imported on first use: ``shvis.accuracy.metric`` stays light."""
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'shvis.accuracy' has no attribute {name!r}")
