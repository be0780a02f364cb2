"""More reference rays where the reference cannot yet judge a model: adaptive refinement.

A vertex needs more rays while its reference's noise (RGB-mean standard error) is not below
``fraction`` of the model's error there (the RGB-mean
:func:`~shvis.accuracy.noise.noise_free_magnitude` of the model's deviation, absolute
units). Each round quadruples the rays of the vertices that need it (halving their noise),
never past ``max_rays``; the new samples come from a seed of their own and are pooled with
the old ones by ray count (the pooled estimate stays unbiased, its stderr is that of all
the rays). It stops when no vertex needs more, or every one that does is at the cap --
those are what the error view marks as below the reference's noise when ``|d|`` is still
within it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pyvista as pv

from shvis.accuracy.noise import noise_free_magnitude
from shvis.accuracy.reference import ReferenceIrradiance, reference_irradiance
from shvis.bake.traced import CancelFn, ProgressFn
from shvis.lighting.environment import Environment
from shvis.lighting.local import NearLight

#: The reference's noise should end below this fraction of the model's error.
NOISE_FRACTION = 0.5
#: Each round multiplies the rays of a vertex that needs more by this.
RAY_GROWTH = 4


def refine_reference(
    mesh: pv.PolyData,
    env: Environment,
    reference: ReferenceIrradiance,
    estimate: np.ndarray,
    max_rays: int,
    *,
    fraction: float = NOISE_FRACTION,
    seed: int = 0,
    lights: Sequence[NearLight] = (),
    progress: ProgressFn | None = None,
    cancel: CancelFn | None = None,
) -> ReferenceIrradiance:
    """``reference`` with more rays wherever its noise is not below ``fraction`` x the error.

    ``estimate`` (V, 3): the model's irradiance at the reference's vertices; ``mesh``,
    ``env`` and ``lights``: what the reference was traced with (same frame).
    ``progress(done, total)`` counts rays (the total shrinks when a round needs fewer
    than the cap allows); ``cancel`` as :func:`~shvis.accuracy.reference.reference_irradiance`
    polls it. Returns a reference whose ``vertex_rays`` say each vertex's count.
    """
    if not 0 < fraction:
        raise ValueError(f"fraction must be > 0, got {fraction}")
    if max_rays % 2:
        raise ValueError(f"max_rays must be even (half per sampling strategy), got {max_rays}")
    estimate = np.asarray(estimate, dtype=np.float64)
    if estimate.shape != reference.irradiance.shape:
        raise ValueError(
            f"estimate has shape {estimate.shape}, the reference {reference.irradiance.shape}"
        )
    mean, stderr = reference.irradiance.copy(), reference.stderr.copy()
    counts = reference.ray_counts().copy()
    done, round_ = 0, 0
    while True:
        error = noise_free_magnitude(estimate - mean, stderr).mean(axis=1)
        need = (stderr.mean(axis=1) >= fraction * error) & (counts < max_rays)
        if not need.any():
            break
        round_ += 1
        added = np.minimum(counts * (RAY_GROWTH - 1), max_rays - counts)
        added[~need] = 0
        total = done + int(np.sum(np.where(need, max_rays - counts, 0)))
        for rays in np.unique(added[need]):
            group = np.flatnonzero(added == rays)
            more = reference_irradiance(
                mesh,
                env,
                rays=int(rays),
                seed=seed + 7919 * round_,
                vertices=reference.vertices[group],
                lights=lights,
                cancel=cancel,
                progress=None
                if progress is None
                else lambda d, _n, base=done, r=int(rays), t=total: progress(base + d * r, t),
            )
            old, new = counts[group, None], float(rays)
            pooled = old + new
            mean[group] = (old * mean[group] + new * more.irradiance) / pooled
            stderr[group] = np.sqrt(old**2 * stderr[group] ** 2 + new**2 * more.stderr**2) / pooled
            counts[group] += int(rays)
            done += len(group) * int(rays)
    return replace(reference, irradiance=mean, stderr=stderr, vertex_rays=counts)
