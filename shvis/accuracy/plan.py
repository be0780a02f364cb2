"""The cheapest light model that meets a target error: ``plan(mesh, env, tol)``.

A model is a :class:`Candidate`: how many lights are taken out of the map -- any of
0 (pure SH), 1, ... up to every light found, each count being what
``extract_lights(env, max_lights=k)`` gives and the display shows for ``--lights k``
(:func:`shvis.lighting.lights.extract_lights`; the k-th light holds every bright region
left over), shadowed per vertex with the display's own shadow rays
(:func:`shvis.bake.light_visibility.light_visibility` at its default count) -- the band limit of the
(residual) SH, and the rays and scheme of the shadowed bake. Every candidate is judged on a
vertex subsample against :func:`shvis.accuracy.reference.reference_irradiance` (no SH), by the
relative error of the shadowed irradiance ``|E - E_ref|`` (mean over RGB, the reference's
own noise taken out: see :func:`shvis.accuracy.error.relative_error`) / mean ``E_ref`` (the
``mean`` metric) and / the vertex's own ``E_ref``, floored (the ``vertex`` metric,
:func:`~shvis.accuracy.error.vertex_relative_error`): the mean and 99th percentile of each
over the subsample, each p99 with its 95 % interval. ``tol`` bounds one metric's mean,
``p99`` (optional) the top of its p99's interval.

Jointly, because they interact: noise grows with lmax at a fixed ray count, and a sun
pushes pure SH's truncation error up. The bakes behind the candidates are shared: the
bake's rays do not depend on lmax, so one bake per (rays, scheme) at the highest lmax gives
every lower lmax by truncation, exactly; and the subsample's rays are those the whole
mesh's bake traces at those vertices.

Cost (seconds) is *counted*, never timed while the plan runs
(:func:`shvis.accuracy.cost.model_cost`): the whole mesh's bake (scene build, its rays,
the lights' first shadow rays), :data:`~shvis.accuracy.cost.FRAMES` frames of what the
renderer spends per vertex slot, and :data:`~shvis.accuracy.cost.TURNS` turns of the
light (each retracing the lights' shadows; pure SH turns for free), at fixed per-unit costs
measured by the benchmarks. So the same mesh, map, tol and seed give the same plan on any
machine and under any load, and a looser tol never returns a costlier model. The
cheapest candidate whose mean error is within ``tol`` wins; when none is, the most
accurate one is returned with ``met=False`` (:func:`choose`, which also fixes the order of
ties: equal cost goes to the simpler model -- fewer lights, then lower lmax, then fewer
rays -- then to the lower mean error, then to the scheme's name).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import pyvista as pv

from shvis.accuracy.cost import FRAMES, TURNS, model_cost
from shvis.accuracy.error import both_relative_errors, quantile_interval
from shvis.accuracy.metric import P99_SAMPLE, SAMPLE, Metric
from shvis.accuracy.reference import ReferenceIrradiance, reference_irradiance
from shvis.bake.baked import BakedMesh
from shvis.bake.light_visibility import light_irradiance, light_visibility
from shvis.bake.settings import BakeSettings
from shvis.bake.traced import bake_vertices
from shvis.bake.transfer import bake
from shvis.lighting.environment import Environment
from shvis.lighting.lights import (
    BASE_SHADOW_RAYS,
    LightSplit,
    extract_lights,
    shadow_ray_count,
)
from shvis.mesh.rays import RayScene
from shvis.sh import n_coeffs

LMAXES = (1, 2, 3, 4, 6, 8)
RAYS = (64, 128, 256, 512, 1024)
SCHEMES = ("fibonacci", "stratified")
#: Shadow rays of the narrowest light: the display's (``LightShadows``), so that what the
#: plan predicts is what is shown; wider lights get more (``shadow_ray_count``).
SHADOW_SAMPLES = BASE_SHADOW_RAYS


@dataclass(frozen=True)
class Candidate:
    """One light model: extracted lights, SH band limit, and the shadowed bake's rays."""

    lights: int
    lmax: int
    rays: int
    scheme: str

    def describe(self) -> str:
        """One line, e.g. ``1 light + SH lmax 2, 256 fibonacci rays``."""
        lights = "pure SH" if not self.lights else f"{self.lights} light(s) + SH"
        return f"{lights} lmax {self.lmax}, {self.rays} {self.scheme} rays"


@dataclass(frozen=True)
class Evaluation:
    """A candidate's predicted errors on the subsample and its counted cost (seconds).

    ``mean_error`` / ``p99_error``: the ``mean`` metric's mean and 99th percentile;
    ``vertex_error`` / ``vertex_p99``: the ``vertex`` metric's
    (:mod:`shvis.accuracy.error`); ``p99_interval`` / ``vertex_p99_interval``: 95 %
    intervals of the two p99s (:func:`~shvis.accuracy.error.quantile_interval`; ``inf``
    above when the subsample is too small to bound them).
    """

    candidate: Candidate
    mean_error: float
    p99_error: float
    bake_seconds: float
    frame_seconds: float
    turn_seconds: float = 0.0
    vertex_error: float = math.nan
    vertex_p99: float = math.nan
    p99_interval: tuple[float, float] = (0.0, math.inf)
    vertex_p99_interval: tuple[float, float] = (0.0, math.inf)

    def error(self, metric: Metric | str = Metric.MEAN) -> float:
        """The mean error by ``metric``."""
        return self.vertex_error if Metric(metric) is Metric.VERTEX else self.mean_error

    def p99(self, metric: Metric | str = Metric.MEAN) -> float:
        """The 99th-percentile error by ``metric``."""
        return self.vertex_p99 if Metric(metric) is Metric.VERTEX else self.p99_error

    def p99_bounds(self, metric: Metric | str = Metric.MEAN) -> tuple[float, float]:
        """The 95 % interval of :meth:`p99` by ``metric``."""
        return self.vertex_p99_interval if Metric(metric) is Metric.VERTEX else self.p99_interval

    def meets(self, tol: float, metric: Metric | str = Metric.MEAN, p99: float | None = None):
        """Whether the mean error is within ``tol`` and, given ``p99``, the p99 surely is.

        "Surely": the top of the p99's 95 % interval is within ``p99``.
        """
        if not self.error(metric) <= tol:
            return False
        return p99 is None or self.p99_bounds(metric)[1] <= p99

    @property
    def cost(self) -> float:
        """Bake seconds + ``FRAMES`` frames + ``TURNS`` turns of the light."""
        return self.bake_seconds + FRAMES * self.frame_seconds + TURNS * self.turn_seconds


@dataclass
class Plan:
    """What :func:`plan` chose, with every candidate it weighed."""

    mesh: pv.PolyData
    env: Environment
    tol: float
    #: The split of every light count weighed, by count (0: no lights, the map itself).
    splits: dict[int, LightSplit]
    chosen: Evaluation
    met: bool
    evaluations: list[Evaluation]
    reference: ReferenceIrradiance
    seconds: float = 0.0
    seed: int = 0
    shadow_samples: int = SHADOW_SAMPLES
    #: The metric ``tol`` bounds, and the bound on its p99 (None: no bound).
    metric: Metric = Metric.MEAN
    p99: float | None = None
    _residual_cache: dict = field(default_factory=dict, repr=False)

    @property
    def candidate(self) -> Candidate:
        """The chosen model."""
        return self.chosen.candidate

    @property
    def split(self) -> LightSplit:
        """The chosen model's split of the map (lights and residual)."""
        return self.splits[self.candidate.lights]

    @property
    def found(self) -> int:
        """Lights the map holds (the most any candidate took out)."""
        return max(self.splits)

    @property
    def lights(self):
        """The chosen model's extracted lights (world frame)."""
        return self.split.lights

    def light_coefficients(self) -> np.ndarray:
        """World-frame SH (n, 3) of the chosen model: the residual when lights are taken."""
        c = self.candidate
        key = (c.lights, c.lmax)
        if key not in self._residual_cache:
            self._residual_cache[key] = (
                self.split.residual_sh(c.lmax) if c.lights else self.env.project(c.lmax)
            )
        return self._residual_cache[key]

    def bake_settings(self) -> BakeSettings:
        """The chosen model's whole-mesh bake: shadowed, its lmax, rays and scheme, the seed."""
        c = self.candidate
        return BakeSettings(c.lmax, "shadowed", c.rays, self.seed, c.scheme)

    def bake(self, **kwargs) -> pv.PolyData:
        """Bake the chosen model on the whole mesh (``kwargs``: progress, cancel, threads)."""
        return bake(self.mesh, **asdict(self.bake_settings()), **kwargs)

    def irradiance(self, baked: pv.PolyData) -> np.ndarray:
        """The model's shadowed irradiance (N, 3) per vertex of ``baked`` (its own bake).

        ``pi sum_i L_i T_i`` (the residual's SH, T holding the 1/pi) plus each light's
        ``E_k C_k`` (cosine visibility) -- what the shader shows, divided by the albedo.
        """
        transfer = np.asarray(BakedMesh.from_polydata(baked).transfer, dtype=np.float64)
        n = n_coeffs(self.candidate.lmax)
        out = np.pi * transfer[:, :n] @ self.light_coefficients()[:n]
        if self.lights:
            visibility = light_visibility(baked, self.lights, self.shadow_samples)
            out += light_irradiance(self.lights, visibility)
        return out

    def summary(self) -> str:
        """What was chosen, its predicted errors and cost, and whether ``tol`` was met."""
        e = self.chosen
        verdict = "meets" if self.met else "does NOT meet (the most accurate one is given)"
        target = f"tol {self.tol:.2%} {self.metric}"
        if self.p99 is not None:
            target += f", p99 {self.p99:.2%}"
        return (
            f"{e.candidate.describe()}: predicted error mean {e.mean_error:.2%} (p99 "
            f"{_p99_text(e, Metric.MEAN)}), vertex {e.vertex_error:.2%} (p99 "
            f"{_p99_text(e, Metric.VERTEX)}); counted cost: bake {e.bake_seconds:.2f} s, "
            f"frame {e.frame_seconds * 1e3:.2f} ms, turn {e.turn_seconds * 1e3:.0f} ms; "
            f"{verdict} {target} "
            f"({len(self.evaluations)} candidates on {len(self.reference.vertices)} vertices, "
            f"reference noise {self.reference_noise():.2%}, planned in {self.seconds:.1f} s)"
        )

    def reference_noise(self) -> float:
        """Mean standard error of the reference relative to its mean irradiance."""
        return float(self.reference.stderr.mean() / max(self.reference.irradiance.mean(), 1e-300))


def _p99_text(e: Evaluation, metric: Metric) -> str:
    """``2.10 %, 95 % in 1.90-2.40 %`` (``> 1.90 %`` above when the sample cannot bound it)."""
    lo, hi = e.p99_bounds(metric)
    top = f"{hi:.2%}" if math.isfinite(hi) else "unbounded"
    return f"{e.p99(metric):.2%}, 95 % in {lo:.2%}..{top}"


def plan(
    mesh: pv.PolyData,
    env: Environment,
    tol: float = 0.01,
    *,
    metric: Metric | str = Metric.MEAN,
    p99: float | None = None,
    sample: int | None = None,
    reference_rays: int = 4096,
    max_lights: int = 8,
    lmaxes: Sequence[int] = LMAXES,
    rays: Sequence[int] = RAYS,
    schemes: Sequence[str] = SCHEMES,
    seed: int = 0,
) -> Plan:
    """The cheapest :class:`Candidate` whose predicted mean error is within ``tol``.

    ``metric``: which relative error ``tol`` bounds (:class:`~shvis.accuracy.error.Metric`:
    ``mean`` divides by the mean irradiance, ``vertex`` by the vertex's own, floored);
    ``p99``: a bound on that metric's 99th percentile, met only when the top of its 95 %
    interval is within it. ``sample`` vertices (seeded, uniformly over the mesh; default
    :data:`~shvis.accuracy.metric.SAMPLE`, ``P99_SAMPLE`` with a ``p99``) are baked for
    every (rays, scheme) and compared with a ``reference_rays`` Monte Carlo reference;
    see the module docstring for the cost; :func:`choose` picks among the evaluations
    (the order of ties is its).
    """
    metric = Metric(metric)
    if not 0 < tol < 1:
        raise ValueError(f"tol must be a fraction in (0, 1), e.g. 0.01, got {tol}")
    if p99 is not None and not 0 < p99 < 10:
        raise ValueError(f"p99 must be a positive fraction, e.g. 0.05, got {p99}")
    if sample is None:
        sample = SAMPLE if p99 is None else P99_SAMPLE
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    ids = np.sort(rng.choice(mesh.n_points, min(sample, mesh.n_points), replace=False))
    reference = reference_irradiance(mesh, env, rays=reference_rays, seed=seed, vertices=ids)
    ref = reference.irradiance

    # one robust scene for the lights' rays and the candidate bakes' alike: on hemisphere
    # rays the two modes answer the same (``shvis bench bake`` counts the differences)
    scene = RayScene(np.asarray(mesh.points), np.asarray(mesh.regular_faces))
    evaluations = []
    try:
        full = extract_lights(env, max_lights=max_lights)
        splits = {k: extract_lights(env, max_lights=k) for k in range(len(full.lights))}
        splits[len(full.lights)] = full
        top = max(lmaxes)
        env_sh = env.project(top)
        residual_sh = {
            (k, lmax): split.residual_sh(lmax) if k else env_sh
            for k, split in splits.items()
            for lmax in lmaxes
        }
        direct = {0: np.zeros_like(ref)}
        shadow_rays = {0: 0}
        for k, split in splits.items():
            if k:
                visibility = light_visibility(
                    mesh, split.lights, SHADOW_SAMPLES, vertices=ids, scene=scene
                )
                direct[k] = light_irradiance(split.lights, visibility)
                shadow_rays[k] = sum(shadow_ray_count(x, SHADOW_SAMPLES) for x in split.lights)
        baked = {}  # (scheme, rays) -> transfer of the subsample
        for scheme in schemes:
            for n_rays in rays:
                settings = BakeSettings(top, "shadowed", n_rays, seed, scheme)
                transfer, _, _ = bake_vertices(mesh, settings, ids, scene=scene)
                baked[scheme, n_rays] = transfer.astype(np.float64)
        for (scheme, n_rays), transfer in baked.items():
            for lmax in lmaxes:
                n = n_coeffs(lmax)
                for lights in splits:
                    sh = residual_sh[lights, lmax]
                    estimate = np.pi * transfer[:, :n] @ sh[:n] + direct[lights]
                    rel, own = both_relative_errors(estimate, reference)
                    cost = model_cost(
                        mesh.n_points, mesh.n_cells, lmax, n_rays, shadow_rays[lights]
                    )
                    evaluations.append(
                        Evaluation(
                            Candidate(lights, lmax, n_rays, scheme),
                            float(rel.mean()),
                            float(np.percentile(rel, 99)),
                            cost.bake,
                            cost.frame,
                            cost.turn,
                            vertex_error=float(own.mean()),
                            vertex_p99=float(np.percentile(own, 99)),
                            p99_interval=quantile_interval(rel),
                            vertex_p99_interval=quantile_interval(own),
                        )
                    )
    finally:
        scene.close()
    chosen, met = choose(evaluations, tol, metric, p99)
    return Plan(
        mesh,
        env,
        tol,
        splits,
        chosen,
        met,
        evaluations,
        reference,
        seconds=time.perf_counter() - start,
        seed=seed,
        metric=metric,
        p99=p99,
    )


def _simpler(e: Evaluation) -> tuple[int, int, int]:
    """The order of simplicity: fewer lights, then lower lmax, then fewer rays."""
    c = e.candidate
    return c.lights, c.lmax, c.rays


def choose(
    evaluations: Sequence[Evaluation],
    tol: float,
    metric: Metric | str = Metric.MEAN,
    p99: float | None = None,
) -> tuple[Evaluation, bool]:
    """The evaluation :func:`plan` picks, and whether it meets ``tol``.

    Parameters
    ----------
    evaluations : sequence of Evaluation
        The candidates weighed (any order: the choice does not depend on it).
    tol : float
        The target mean error (a fraction) by ``metric``; a candidate meets it when
        :meth:`Evaluation.meets` (``error(metric) <= tol`` and, given ``p99``, the top of
        that metric's p99 interval ``<= p99``). "Mean error" below is by ``metric``.
    metric : Metric or str
        ``mean`` or ``vertex`` (:class:`~shvis.accuracy.error.Metric`).
    p99 : float, optional
        A bound on the 99th percentile of ``metric``'s error.

    Returns
    -------
    chosen : Evaluation
        The cheapest candidate that meets ``tol``; ties of equal cost go to the simpler
        model (fewer lights, then lower lmax, then fewer rays), then to the lower mean
        error, then to the scheme's name. When none meets ``tol``: the most accurate
        (lowest mean error), ties going to the cheaper, then the simpler, then the name.
    met : bool
        Whether ``chosen`` meets ``tol``.

    Raises
    ------
    ValueError
        When ``evaluations`` is empty.
    """
    if not evaluations:
        raise ValueError("no candidates to choose from")
    metric = Metric(metric)
    meeting = [e for e in evaluations if e.meets(tol, metric, p99)]
    if meeting:
        best = min(
            meeting, key=lambda e: (e.cost, *_simpler(e), e.error(metric), e.candidate.scheme)
        )
        return best, True
    best = min(
        evaluations, key=lambda e: (e.error(metric), e.cost, *_simpler(e), e.candidate.scheme)
    )
    return best, False
