"""``plan``: candidates judged against the SH-free reference; the cheapest that meets tol."""

import itertools
import subprocess
import sys

import numpy as np
import pytest

from shvis.accuracy.cost import FRAMES
from shvis.accuracy.plan import Candidate, Evaluation, choose, plan
from shvis.accuracy.reference import reference_irradiance
from shvis.bake import bake
from shvis.bake.settings import BakeSettings
from shvis.bake.traced import bake_vertices
from shvis.lighting import synthetic as S
from shvis.mesh import generate as G


@pytest.fixture(scope="module")
def scene():
    return G.demo_scene(8000)


def test_a_subsample_bake_traces_the_rays_of_the_whole_bake(scene):
    ids = np.array([5, 77, 1234, 4000, 7000])
    whole = bake(scene, 4, "shadowed", 64, seed=3, scheme="fibonacci")
    transfer, ao, bent = bake_vertices(scene, BakeSettings(4, "shadowed", 64, 3, "fibonacci"), ids)
    np.testing.assert_allclose(transfer, whole["sh_transfer"][ids], atol=1e-7)
    np.testing.assert_array_equal(ao.astype(np.float32), whole["ao"][ids])
    np.testing.assert_allclose(bent, whole["bent_normal"][ids], atol=1e-6)


def test_under_a_sun_the_plan_takes_the_light_out_and_its_prediction_holds(scene):
    env = S.sun_sky().to_environment(512)
    result = plan(scene, env, tol=0.02, sample=96, rays=(64, 256), lmaxes=(2, 4))
    assert result.met and result.candidate.lights == 1
    assert result.chosen.mean_error <= 0.02
    pure = [e for e in result.evaluations if e.candidate.lights == 0]
    assert min(e.mean_error for e in pure) > 2 * result.chosen.mean_error  # SH alone is worse
    # the chosen model on the whole mesh, checked on other vertices by another reference
    baked = result.bake()
    others = np.random.default_rng(9).choice(scene.n_points, 80, replace=False)
    check = reference_irradiance(scene, env, rays=4096, seed=11, vertices=others)
    model = result.irradiance(baked)[others]
    rel = np.abs(model - check.irradiance).mean(axis=1) / check.irradiance.mean()
    noise = check.stderr.mean() / check.irradiance.mean()
    assert rel.mean() < 2 * result.chosen.mean_error + 2 * noise


def test_without_a_sun_nothing_is_extracted_and_pure_sh_is_chosen(scene):
    env = S.gradient().to_environment(256)
    result = plan(scene, env, tol=0.05, sample=64, rays=(64,), lmaxes=(1, 2))
    assert not result.found and result.candidate.lights == 0 and result.met


def test_an_unreachable_tol_says_so_and_gives_the_most_accurate(scene):
    env = S.sun_sky().to_environment(256)
    result = plan(scene, env, tol=1e-6, sample=48, rays=(64,), lmaxes=(1, 2))
    assert not result.met
    assert result.chosen.mean_error == min(e.mean_error for e in result.evaluations)
    assert "does NOT meet" in result.summary()
    assert (result.chosen, result.met) == choose(result.evaluations, 1e-6)  # plan uses it


def evaluation(error, cost, lights=0, lmax=2, rays=64, scheme="fibonacci"):
    """A hand-made evaluation of ``cost`` seconds, all of it bake time."""
    return Evaluation(Candidate(lights, lmax, rays, scheme), error, 2 * error, cost, 0.0)


def chosen_in_every_order(evaluations, tol):
    """:func:`choose` over every order of ``evaluations``: one answer, returned."""
    answers = {choose(list(order), tol) for order in itertools.permutations(evaluations)}
    assert len(answers) == 1, answers
    return answers.pop()


def test_the_cheapest_candidate_that_meets_tol_wins():
    cheap_but_poor = evaluation(0.05, 1.0)
    cheapest_meeting = evaluation(0.009, 2.0, lmax=4)
    exact_but_dear = evaluation(0.001, 30.0, lights=1, rays=1024)
    on_the_line = evaluation(0.01, 5.0, lmax=6)  # mean_error == tol meets it
    chosen, met = chosen_in_every_order(
        [cheap_but_poor, exact_but_dear, cheapest_meeting, on_the_line], 0.01
    )
    assert met and chosen is cheapest_meeting
    chosen, met = choose([cheap_but_poor, exact_but_dear, on_the_line], 0.01)
    assert met and chosen is on_the_line


def test_the_cost_weighs_frame_work_by_the_frames():
    """Cost = bake seconds + FRAMES x frame seconds: a quick bake that is slow per frame
    loses to a slower bake that is quick per frame."""
    quick_bake = Evaluation(Candidate(1, 2, 64, "fibonacci"), 0.005, 0.01, 1.0, 3.0 / FRAMES)
    quick_frames = Evaluation(Candidate(0, 4, 256, "fibonacci"), 0.008, 0.02, 2.5, 1.0 / FRAMES)
    assert quick_bake.cost == pytest.approx(4.0) and quick_frames.cost == pytest.approx(3.5)
    assert choose([quick_bake, quick_frames], 0.01) == (quick_frames, True)


def test_equal_costs_go_to_fewer_lights_then_lower_lmax_then_fewer_rays():
    ladder = [
        evaluation(0.001, 3.0, lights=1, lmax=1, rays=64),  # more lights: last
        evaluation(0.002, 3.0, lights=0, lmax=4, rays=64),  # higher lmax
        evaluation(0.003, 3.0, lights=0, lmax=2, rays=256),  # more rays
        evaluation(0.004, 3.0, lights=0, lmax=2, rays=128),  # the simplest
    ]
    for k in range(len(ladder)):
        chosen, met = chosen_in_every_order(ladder[k:], 0.01)
        assert met and chosen is ladder[-1], k
    # with the simplest gone, the next simplest, and so on up the ladder
    for k in range(1, len(ladder)):
        chosen, _ = chosen_in_every_order(ladder[:k], 0.01)
        assert chosen is ladder[k - 1]
    # the same model but for the scheme: the lower error, then the scheme's name
    fib = evaluation(0.004, 3.0, scheme="fibonacci")
    strat = evaluation(0.003, 3.0, scheme="stratified")
    assert chosen_in_every_order([fib, strat], 0.01)[0] is strat
    twin = evaluation(0.004, 3.0, scheme="stratified")
    assert chosen_in_every_order([fib, twin], 0.01)[0] is fib


def test_when_none_meets_tol_the_most_accurate_is_given_with_met_false():
    candidates = [
        evaluation(0.08, 1.0),
        evaluation(0.03, 9.0, lights=2, lmax=8, rays=1024),
        evaluation(0.05, 2.0, lmax=4),
    ]
    chosen, met = chosen_in_every_order(candidates, 0.01)
    assert not met and chosen is candidates[1]
    # equally accurate: the cheaper, then the simpler
    dear, cheap = evaluation(0.03, 9.0, lights=1), evaluation(0.03, 4.0, lights=2)
    assert chosen_in_every_order([dear, cheap], 0.01) == (cheap, False)
    simple, busy = evaluation(0.03, 4.0, lights=0), evaluation(0.03, 4.0, lights=1)
    assert chosen_in_every_order([busy, simple], 0.01) == (simple, False)
    with pytest.raises(ValueError, match="no candidates"):
        choose([], 0.01)


def test_the_vertex_metric_and_a_p99_bound_choose_by_their_own_figures():
    """Hand-made: the cheap model is fine on average but 20 % off in the shadows (vertex
    metric); the dear one is good by both. tol 1 % mean picks the cheap one, 1 % vertex
    the dear one. A p99 bound of 5 % is met only where the top of the p99's interval is
    within it: not by a candidate whose interval is unbounded (too few vertices)."""
    cheap = Evaluation(
        Candidate(0, 2, 64, "fibonacci"), 0.008, 0.03, 1.0, 0.0,
        vertex_error=0.2, vertex_p99=0.9, p99_interval=(0.02, 0.04),
        vertex_p99_interval=(0.5, 1.2),
    )  # fmt: skip
    dear = Evaluation(
        Candidate(1, 4, 256, "fibonacci"), 0.004, 0.02, 5.0, 0.0,
        vertex_error=0.009, vertex_p99=0.04, p99_interval=(0.015, 0.03),
        vertex_p99_interval=(0.03, 0.045),
    )  # fmt: skip
    unbounded = Evaluation(
        Candidate(1, 3, 128, "fibonacci"), 0.005, 0.02, 3.0, 0.0,
        vertex_error=0.0095, vertex_p99=0.03, p99_interval=(0.015, np.inf),
        vertex_p99_interval=(0.02, np.inf),
    )  # fmt: skip
    both = [cheap, dear, unbounded]
    assert choose(both, 0.01) == (cheap, True)
    assert choose(both, 0.01, "vertex") == (unbounded, True)
    assert choose(both, 0.01, "vertex", p99=0.05) == (dear, True)
    assert choose(both, 0.01, "mean", p99=0.035) == (dear, True)  # cheap's top is 4 %
    assert choose(both, 0.01, "vertex", p99=0.01) == (dear, False)  # none: most accurate


def test_plan_judges_by_the_metric_asked_for_and_bounds_the_p99(scene):
    """Under a sun the shadows make the vertex metric larger than the mean one; a plan for
    1 % vertex error and a 5 % p99 meets both by its own predictions (or says it does not),
    judging 1024 vertices so that the p99 can be bounded."""
    env = S.sun_sky().to_environment(256)
    result = plan(
        scene, env, tol=0.05, metric="vertex", p99=0.3, rays=(64, 256), lmaxes=(2, 4),
        schemes=("fibonacci",), reference_rays=1024,
    )  # fmt: skip
    assert len(result.reference.vertices) == 1024
    e = result.chosen
    assert all(x.vertex_error > x.mean_error for x in result.evaluations)
    assert result.met == (e.vertex_error <= 0.05 and e.vertex_p99_interval[1] <= 0.3)
    assert result.met, result.summary()
    lo, hi = e.vertex_p99_interval
    assert lo <= e.vertex_p99 <= hi
    assert "vertex" in result.summary() and "p99 30.00%" in result.summary()
    cheapest = min(
        (
            x
            for x in result.evaluations
            if x.vertex_error <= 0.05 and x.vertex_p99_interval[1] <= 0.3
        ),
        key=lambda x: x.cost,
    )
    assert e.cost == cheapest.cost


def test_the_cli_takes_the_metric_and_the_p99_and_writes_both_metrics(tmp_path):
    import json

    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "plan", "demo", "--tol", "5%", "--metric", "vertex",
         "--p99", "40%", "--sample", "1024", "--json"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode in (0, 1), res.stderr
    out = json.loads(res.stdout)
    assert (out["metric"], out["tol"], out["p99"], out["sample"]) == ("vertex", 0.05, 0.4, 1024)
    chosen = out["chosen"]
    for key in ("mean_error", "p99_error", "vertex_error", "vertex_p99"):
        assert 0 <= chosen[key] < 10
    lo, hi = chosen["vertex_p99_interval"]
    assert lo <= chosen["vertex_p99"] and (hi is None or chosen["vertex_p99"] <= hi)
    meets = chosen["vertex_error"] <= 0.05 and hi is not None and hi <= 0.4
    assert out["met"] == meets and (res.returncode == 0) == meets
    bad = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "plan", "demo", "--metric", "median"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "median" in bad.stderr


def test_the_cli_prints_the_choice(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "plan", "demo", "--tol", "3%", "--sample", "48"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    assert "chosen: 1 light(s) + SH" in res.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "plan", "demo", "--tol", "150%"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "fraction in (0, 1)" in bad.stderr


def test_the_plan_weighs_every_light_count_and_predicts_what_the_display_shows(scene):
    """0, 1, ... k lights are candidates, each what ``--lights k`` shows; the chosen
    model's predicted error is the error of the display's own model (the CPU picture the
    shader is held to: the display's shadow rays, the same residual) on the subsample."""
    from shvis.accuracy.error import relative_error
    from shvis.bake.light_visibility import LightShadows
    from shvis.lighting.lights import extract_lights
    from shvis.shading.display import DisplayState
    from shvis.shading.shade import ObjectLight, model_irradiance

    sky = S.sun_sky() + S.cap((-0.5, 0.7, 0.2), 4.0, (60.0, 50.0, 40.0))  # two lights
    env = sky.to_environment(512)
    result = plan(scene, env, tol=0.5, sample=64, rays=(64,), lmaxes=(2,), schemes=("fibonacci",))
    counts = sorted({e.candidate.lights for e in result.evaluations})
    assert counts == list(range(result.found + 1)) and result.found >= 2
    baked = bake(scene, 2, "shadowed", 64, seed=0, scheme="fibonacci")
    for evaluation in result.evaluations:
        k = evaluation.candidate.lights
        split = extract_lights(env, max_lights=k) if k else None
        lights = split.lights if split else ()
        sh = split.residual_sh(2) if split else env.project(2)
        visibility = LightShadows(baked).visibility(lights) if lights else None
        lit = ObjectLight(sh, lights, visibility)
        shown = model_irradiance(baked, lit, DisplayState(lmax=2, ao_exponent=0.0))
        ids = result.reference.vertices
        measured = relative_error(shown[ids], result.reference).mean()
        assert measured == pytest.approx(evaluation.mean_error, rel=1e-6, abs=1e-9), k


def plans_under_load(command: list[str], runs: int = 5) -> list[dict]:
    """The ``chosen`` models of ``runs`` copies of ``command`` run at once beside a spinning
    process: ``runs + 1`` processes on the cores, each plan's machine a busy one."""
    import json
    import os

    burn = "import time\nt = time.time()\nwhile time.time() - t < 600: pass"
    burner = subprocess.Popen([sys.executable, "-c", burn])
    try:
        plans = [
            subprocess.Popen(
                command,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                env={**os.environ, "OPENBLAS_NUM_THREADS": "2"},
            )  # fmt: skip
            for _ in range(runs)
        ]
        outputs = [p.communicate(timeout=900) for p in plans]
    finally:
        burner.kill()
    for p, (_, err) in zip(plans, outputs, strict=True):
        assert p.returncode in (0, 1), err
    return [json.loads(out)["chosen"] for out, _ in outputs]


def test_the_same_scene_gets_the_same_plan_under_load():
    """Costs are counted, not timed: five ``shvis plan demo --tol 2% --json`` runs at once
    beside a spinning process return the same model."""
    chosen = plans_under_load(
        [sys.executable, "-m", "shvis.cli", "plan", "demo", "--tol", "2%", "--json"]
    )
    assert all(c == chosen[0] for c in chosen), chosen


def test_a_scanned_mesh_under_a_real_map_gets_the_same_plan_under_load():
    """The Stanford bunny (a real scan, open at the bottom) under Blender's interior map (a
    real HDR photograph): five ``shvis plan`` runs at once beside a spinning process choose
    the same model at the same counted cost."""
    from shvis.bench.maps import public_maps
    from shvis.bench.meshes import public_mesh

    mesh = public_mesh("stanford-bunny")
    (env,) = [p for p in public_maps() if p.name == "blender-interior.exr"]
    chosen = plans_under_load(
        [
            sys.executable,
            "-m",
            "shvis.cli",
            "plan",
            str(mesh),
            "--env",
            str(env),
            "--tol",
            "2%",
            "--json",
        ]  # fmt: skip
    )
    assert all(c == chosen[0] for c in chosen), chosen


@pytest.mark.parametrize("sky", ["sun sky", "overcast", "night"])
def test_a_looser_tol_never_returns_a_costlier_model(scene, sky):
    """On each of ``shvis bench accuracy``'s skies, over tol 0.5-10 % (both metrics)."""
    from shvis.bench.accuracy import scenes

    env = scenes(256)[sky]
    result = plan(scene, env, tol=0.02, sample=64, rays=(64, 256), lmaxes=(1, 2, 4))
    for metric in ("mean", "vertex"):
        tols = np.linspace(0.005, 0.1, 40)
        costs = [choose(result.evaluations, tol, metric=metric)[0].cost for tol in tols]
        assert all(b <= a for a, b in zip(costs, costs[1:], strict=False)), (metric, costs)
    again = plan(scene, env, tol=0.02, sample=64, rays=(64, 256), lmaxes=(1, 2, 4))
    assert [e.cost for e in again.evaluations] == [e.cost for e in result.evaluations]
