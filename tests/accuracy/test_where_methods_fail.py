"""The hybrid model exactly where methods are known to fail: a sun half below a surface's
horizon, a hard horizon that makes the residual's SH ring, and more lamps than lights."""

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import bake
from shvis.bake.light_visibility import LightShadows
from shvis.lighting import synthetic as S
from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.irradiance import irradiance_reference, irradiance_sh
from shvis.lighting.lights import extract_lights
from shvis.mesh import prepare_mesh
from shvis.sh.windowing import reconstruction_minimum
from shvis.shading.display import DisplayState
from shvis.shading.shade import ObjectLight, model_irradiance

SUN = 5000.0


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def texel_map(radiance_of, width=1024):
    """A lat-long map whose texels hold ``radiance_of(centre directions)`` (H, W, 3)."""
    dirs = latlong_directions(width // 2, width)
    return Environment.from_array(radiance_of(dirs), "latlong")


@pytest.mark.parametrize("elevation_deg", [1.0, -1.0], ids=["centre above", "centre below"])
def test_a_sun_straddling_the_horizon_lights_the_plane_by_its_upper_part_only(elevation_deg):
    """Sun of radius 3 degrees centred 1 degree above / below a plane's horizon: the part of
    the disc under the plane is cut and the rest weighed by its own cosine; against every
    texel of the map (exact). The point law E max(0, n . d) V is 33 % / 38 % off here."""
    radius, elevation = np.radians(3.0), np.radians(elevation_deg)
    d = np.array([np.cos(elevation), np.sin(elevation), 0.0])
    env = texel_map(lambda w: np.where((w @ d > np.cos(radius))[..., None], SUN, 0.1) * np.ones(3))
    split = extract_lights(env, max_lights=1)
    assert len(split.lights) == 1
    plane = prepare_mesh(
        pv.Plane(i_size=4, j_size=4, i_resolution=4, j_resolution=4, direction=(0, 1, 0))
    )
    baked = bake(plane, 2, "shadowed", 256)
    shadows = LightShadows(baked, samples=256)
    visibility = shadows.visibility(split.lights)
    centre = int(np.argmin(np.linalg.norm(baked.points, axis=1)))
    lit = ObjectLight(split.residual_sh(2), split.lights, visibility)
    estimate = model_irradiance(baked, lit, DisplayState(lmax=2))[centre]
    exact = irradiance_reference(env, np.array([[0.0, 1.0, 0.0]]))[0]  # every texel
    np.testing.assert_allclose(estimate, exact, rtol=0.02)
    pure = model_irradiance(baked, env.project(2), DisplayState(lmax=2))[centre]
    assert np.all(np.abs(pure - exact) > 5 * np.abs(estimate - exact))
    shadows.close()


def test_the_residual_of_a_hard_horizon_is_de_rung_to_non_negative_irradiance():
    """Sky 1 above, black ground below, and a sun: the residual's plain projection makes
    the irradiance of a downward surface (truly 0) negative; residual_sh's window does not."""
    sun = unit((0.3, 0.8, 0.5))
    env = texel_map(
        lambda w: (
            (
                np.where((w[..., 1] > 0)[..., None], 1.0, 0.0)
                + np.where((w @ sun > np.cos(np.radians(2.0)))[..., None], SUN, 0.0)
            )
            * np.ones(3)
        )
    )
    split = extract_lights(env)
    assert len(split.lights) == 1
    for lmax in (2, 4, 8):
        raw = split.residual.project(lmax)
        assert reconstruction_minimum(irradiance_sh(raw)) < -1e-7
        windowed = split.residual_sh(lmax)
        assert reconstruction_minimum(irradiance_sh(windowed)) > -1e-8  # dering's floor
        np.testing.assert_allclose(windowed[0], raw[0])  # the flux (DC) is untouched


def test_unextracted_lamps_are_not_blurred_by_the_ringing_rule():
    """Lamps left in the map (none taken out) ring in radiance, not in irradiance: no
    window, the residual's SH is its plain projection (windowing radiance would cost
    accuracy)."""
    rng = np.random.default_rng(4)
    sky = S.constant(0.01)
    for _ in range(24):
        sky = sky + S.cap(unit(rng.normal(size=3)), 1.0, float(rng.uniform(50, 400)))
    split = extract_lights(sky.to_environment(1024), max_lights=0)
    raw = split.residual.project(8)
    assert reconstruction_minimum(raw) < 0  # the radiance rings
    np.testing.assert_array_equal(split.residual_sh(8), raw)


def test_more_lamps_than_lights_go_to_the_last_light_with_the_flux():
    rng = np.random.default_rng(3)
    sky = S.constant(0.01)
    for _ in range(24):
        d = rng.normal(size=3)
        sky = sky + S.cap(unit(d), 1.0, float(rng.uniform(50, 400)))
    env = sky.to_environment(1024)
    split = extract_lights(env, max_lights=8)
    assert len(split.lights) == 8
    h, w = env.data.shape[:2]
    omega = latlong_row_solid_angles(h, w)[:, None, None]
    total = (env.data.astype(float) * omega).sum(axis=(0, 1))
    kept = (split.residual.data.astype(float) * omega).sum(axis=(0, 1))
    np.testing.assert_allclose(kept + sum(x.irradiance for x in split.lights), total, rtol=1e-6)
    assert split.residual.data.max() < 0.1  # the 16 weaker lamps are the last light's texels
    last = split.lights[-1]
    assert (last.texel_dirs @ last.direction < np.cos(np.radians(5))).mean() > 0.5  # scattered
    brightest = [float(x.irradiance @ (0.2126, 0.7152, 0.0722)) for x in split.lights[:-1]]
    assert brightest == sorted(brightest, reverse=True)  # the seven brightest, in order


def test_a_broad_glow_stays_in_the_sh_and_the_sh_is_enough():
    """A 25-degree glow 8x the sky is no sun: it may be offered as a broad light, but pure
    SH meets 2 % (against the SH-free reference) and, needing no shadow rays, costs less:
    the plan takes no light."""
    from shvis.accuracy.plan import plan
    from shvis.mesh import generate as G

    env = (S.gradient() + S.cap((0.4, 0.8, 0.45), 25.0, 8.0)).to_environment(512)
    result = plan(G.demo_scene(8000), env, 0.02, sample=128, reference_rays=2048)
    assert result.met and result.candidate.lights == 0
