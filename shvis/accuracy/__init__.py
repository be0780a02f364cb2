"""``shvis.accuracy``: judging a model -- the ray-traced reference, errors, curves, the plan.

:func:`~shvis.accuracy.reference.reference_irradiance` traces shadowed irradiance per
vertex with no SH (the oracle; mean and standard error per vertex),
:mod:`~shvis.accuracy.error` measures a model against it (relative error, reference noise
taken out), :mod:`~shvis.accuracy.curves` charts error against lmax and
:func:`~shvis.accuracy.plan.plan` picks the cheapest model that meets a tolerance.
Nothing here touches OpenGL or Qt.
"""

from shvis.accuracy.plan import Plan, plan
from shvis.accuracy.reference import (
    Placement,
    ReferenceIrradiance,
    placed_references,
    reference_irradiance,
)

__all__ = [
    "Placement",
    "Plan",
    "ReferenceIrradiance",
    "placed_references",
    "plan",
    "reference_irradiance",
]
