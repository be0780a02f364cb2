"""How wrong each light model is on a mesh: error per vertex and error versus lmax.

Everything here is in the mesh's object frame and compares the ``sh_ao`` model's
irradiance (:func:`shvis.shading.shade.model_irradiance`: SH with the bake's AO rule, plus
the extracted lights' shadowed direct term) with a ray-traced
:class:`~shvis.accuracy.reference.ReferenceIrradiance` of every vertex, by
:func:`shvis.accuracy.error.relative_error`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.accuracy.error import relative_error
from shvis.accuracy.reference import ReferenceIrradiance
from shvis.bake.baked import BakedMesh
from shvis.lighting.environment import Environment
from shvis.lighting.lights import LightSplit
from shvis.shading.display import DisplayState
from shvis.shading.shade import ObjectLight, model_irradiance


@dataclass(frozen=True)
class ErrorCurve:
    """Mean and p99 relative error of one model family at each lmax."""

    label: str
    lmaxes: tuple[int, ...]
    mean: tuple[float, ...]
    p99: tuple[float, ...]


def error_stats(errors: np.ndarray) -> tuple[float, float]:
    """(mean, p99) of per-vertex relative errors."""
    return float(np.mean(errors)), float(np.percentile(errors, 99))


def error_curves(
    baked: pv.PolyData,
    env: Environment,
    reference: ReferenceIrradiance,
    split: LightSplit | None = None,
    visibility: np.ndarray | None = None,
    lmaxes: Sequence[int] | None = None,
) -> list[ErrorCurve]:
    """Error versus lmax of pure SH of ``env`` and, given ``split``, of the hybrid.

    ``env`` and ``split`` are in the object frame; ``visibility`` (N, K, 3) is that of the
    split's lights. ``lmaxes`` default to every band the bake holds.
    """
    lmaxes = (
        tuple(range(BakedMesh.from_polydata(baked).lmax + 1)) if lmaxes is None else tuple(lmaxes)
    )
    top = max(lmaxes)
    pure = env.project(top)
    families = [("pure SH", lambda lmax: pure[: (lmax + 1) ** 2], ())]
    if split is not None and split.lights:
        families.append((f"{len(split.lights)} light(s) + SH", split.residual_sh, split.lights))
    curves = []
    for label, sh_at, lights in families:
        stats = []
        for lmax in lmaxes:
            lit = ObjectLight(sh_at(lmax), lights, visibility if lights else None)
            estimate = model_irradiance(baked, lit, DisplayState(lmax=lmax))
            stats.append(error_stats(relative_error(estimate, reference)))
        curves.append(ErrorCurve(label, lmaxes, *(tuple(s) for s in zip(*stats, strict=True))))
    return curves
