"""``plan``: candidates judged against the SH-free reference; the cheapest that meets tol."""

import subprocess
import sys

import numpy as np
import pytest

from shvis.accuracy.plan import plan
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
