"""The path tracer the accuracy chart is judged beside: Mitsuba 3 computes the irradiance asked for.

Oracles: on a convex sphere nothing blocks a ray, so Mitsuba's estimate must converge to
the map's exact every-texel irradiance sum (a brute-force closed form); on the demo scene,
with contact shadows, to shvis's own MIS reference (a different estimator with its own
sampler and ray tracer: two estimates of one integral agree only if both are right).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.reference import reference_irradiance
from shvis.bench.mitsuba_irradiance import MitsubaMissing, mitsuba_irradiance, require_mitsuba
from shvis.lighting import synthetic as S
from shvis.lighting.irradiance import irradiance_reference
from shvis.mesh import generate as G
from shvis.sh.euler import axis_rotation


@pytest.fixture(scope="module")
def sunny():
    """The sun sky turned off every axis (a convention slip would move the sun)."""
    turn = axis_rotation("y", 0.7) @ axis_rotation("x", 0.3)
    return S.sun_sky().to_environment(256).rotated(turn)


def test_on_a_convex_sphere_mitsuba_converges_to_the_exact_irradiance(sunny):
    sphere = pv.Sphere(radius=1.0, theta_resolution=24, phi_resolution=24)
    sphere = sphere.compute_normals(point_normals=True)
    exact = irradiance_reference(sunny, np.asarray(sphere.point_data["Normals"], float))
    scale = exact.mean()
    errors = {}
    for spp in (256, 4096):
        est = mitsuba_irradiance(sphere, sunny, spp, seed=3)
        assert est.irradiance.shape == exact.shape and est.seconds > 0
        errors[spp] = np.abs(est.irradiance - exact).mean(axis=1).mean() / scale
    # unbiased: the error falls as 1/sqrt(spp) (16x the samples: 4x less, within noise)
    assert errors[4096] < 0.01, errors
    assert 2.5 < errors[256] / errors[4096] < 6.5, errors
    bias = (est.irradiance - exact).mean() / scale
    assert abs(bias) < 0.003, bias


def test_with_contact_shadows_mitsuba_and_the_reference_agree():
    mesh = G.demo_scene(4000)
    env = S.sun_sky().to_environment(256).rotated(axis_rotation("y", np.radians(160.0)))
    ids = np.arange(0, mesh.n_points, 13)
    ref = reference_irradiance(mesh, env, rays=2048, seed=1, vertices=ids)
    est = mitsuba_irradiance(mesh, env, 2048, seed=2, vertices=ids)
    scale = ref.irradiance.mean()
    # the mean over ~300 vertices: noise averages out, a wrong shadow or weight does not
    bias = (est.irradiance - ref.irradiance).mean() / scale
    assert abs(bias) < 0.01, bias
    # per vertex within the two estimates' noise (Mitsuba's at 2048 spp is about the
    # reference's at 2048 rays: sqrt(2) x its stderr in all)
    z = (est.irradiance - ref.irradiance) / np.maximum(np.sqrt(2.0) * ref.stderr, 1e-9)
    assert np.mean(np.abs(z) < 3.0) > 0.97, np.mean(np.abs(z) < 3.0)
    shadowed = ref.irradiance.mean(axis=1) < 0.5 * ref.irradiance.mean()
    assert shadowed.sum() > 10  # the scene's contact shadows are in the sample


def test_without_mitsuba_the_error_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "mitsuba", None)  # import mitsuba -> ImportError
    with pytest.raises(MitsubaMissing, match=r"pip install 'shvis\[versus\]'.*libllvm19"):
        require_mitsuba()


def test_versus_belongs_to_the_accuracy_suite(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "bench", "sh", "--versus", "mitsuba",
         "--quick", "--out-dir", str(tmp_path)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 2, res.stderr
    assert "--versus belongs to `shvis bench accuracy`" in res.stderr
    assert not list(tmp_path.iterdir())
