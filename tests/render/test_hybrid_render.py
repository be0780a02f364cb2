"""Extracted lights in the picture: GPU = CPU, visibility retraced on turns, the error view."""

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.error import relative_error
from shvis.accuracy.reference import ReferenceIrradiance, reference_irradiance
from shvis.bake import bake
from shvis.bake.light_visibility import LightShadows
from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_directions
from shvis.lighting.lights import DirectionalLight, extract_lights
from shvis.mesh import prepare_mesh
from shvis.render.scene import set_view
from shvis.render.sh_actor import add_sh_mesh
from shvis.sh.euler import axis_rotation
from shvis.shading.display import DisplayState
from shvis.shading.shade import ObjectLight, model_irradiance
from tests.render.conftest import gpu_matches_cpu, image_diff, shot

SUN = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])


def sun_and_sky(width=512, sky=0.5, sun=4000.0, radius_deg=2.0):
    """A constant sky plus a bright disc around ``SUN`` (lat-long texels, exact flux)."""
    h = width // 2
    dirs = latlong_directions(h, width)
    data = np.full((h, width, 3), sky)
    data[dirs @ SUN > np.cos(np.radians(radius_deg))] = sun
    return Environment.from_array(data, "latlong")


@pytest.fixture(scope="module")
def hybrid_scene(blob_mesh):
    env = sun_and_sky()
    split = extract_lights(env, max_lights=4)
    assert len(split.lights) == 1
    baked = bake(blob_mesh, 4, "shadowed", 64)
    return baked, env, split


@pytest.mark.parametrize("path", ["attributes", "texture"])
def test_gpu_with_lights_equals_the_cpu_reference_after_turning_the_object(
    plotter, hybrid_scene, path
):
    baked, _, split = hybrid_scene
    ctrl = add_sh_mesh(
        plotter, baked, split.residual.project(4), lights=split.lights, exposure=-6.0, path=path
    )
    set_view(plotter, baked, "iso")
    for turn in (np.eye(3), axis_rotation("y", 1.1) @ axis_rotation("x", 0.5)):
        ctrl.set_rotation(turn)
        assert gpu_matches_cpu(plotter, ctrl).mean() > 10
    # the lights are in the picture: without them (same residual SH) it is darker
    ctrl.set_display(mode="sh_ao")
    with_lights = shot(plotter)
    ctrl.set_lights(())
    assert shot(plotter).mean() < with_lights.mean() - 5


def test_band_views_show_the_sh_part_alone(plotter, hybrid_scene):
    baked, _, split = hybrid_scene
    light = split.residual.project(4)
    ctrl = add_sh_mesh(plotter, baked, light, lights=split.lights, mode="band:1")
    set_view(plotter, baked, "iso")
    with_lights = shot(plotter)
    ctrl.set_lights(())
    assert image_diff(with_lights, shot(plotter))[1] <= 1


def test_visibility_is_traced_again_only_when_the_object_frame_direction_changes(hybrid_scene):
    baked, _, split = hybrid_scene
    shadows = LightShadows(baked, samples=8)
    light = split.lights[0]
    first = shadows.visibility([light])
    assert shadows.traced == 1
    again = shadows.visibility([light])
    assert shadows.traced == 0 and np.array_equal(first, again)
    opposite = DirectionalLight(-light.direction, light.radius, light.irradiance)
    turned = shadows.visibility([opposite])
    assert shadows.traced == 1
    # the sun from below: the blob's underside is lit, its top is not
    normals = np.asarray(baked.point_data["Normals"])
    top = normals @ light.direction > 0.5
    assert first[top, 0].mean() > 0.5 and turned[top, 0].max() == 0.0
    assert turned[normals @ light.direction < -0.5, 0].mean() > 0.5
    shadows.close()


def test_the_hybrid_model_on_an_open_plane_is_the_closed_form():
    """Sky L and a sun of irradiance E_s at angle theta on an unoccluded plane:
    E = pi L + E_s cos(theta) (the residual is the constant sky: l = 0 is exact)."""
    plane = prepare_mesh(pv.Plane(i_resolution=4, j_resolution=4, direction=(0, 1, 0)))
    env = sun_and_sky()
    split = extract_lights(env, max_lights=1)
    (light,) = split.lights
    baked = bake(plane, 2, "shadowed", 256)
    shadows = LightShadows(baked)
    visibility = shadows.visibility(split.lights)
    estimate = model_irradiance(
        baked,
        ObjectLight(split.residual.project(2), split.lights, visibility),
        DisplayState(lmax=2),
    )
    expected = np.pi * 0.5 + light.irradiance * SUN[1]
    np.testing.assert_allclose(estimate, np.broadcast_to(expected, estimate.shape), rtol=0.01)
    shadows.close()


@pytest.mark.parametrize("path", ["attributes", "texture"])
def test_the_gpu_direct_term_on_an_open_plane_is_the_closed_form(plotter, path):
    """The picture's pixels against ``rho (pi L + E_s cos theta) / pi`` (sky L, a sun of
    irradiance E_s at angle theta, an unoccluded plane), with a linear tonemap and a power
    of 1: grey level ``255 x 2^EV x that``. The sun is 90 % of the light, so a direct
    term 10 % off moves the brightest channel by about 15 grey levels."""
    plane = prepare_mesh(pv.Plane(i_resolution=4, j_resolution=4, direction=(0, 1, 0)))
    env = sun_and_sky()
    split = extract_lights(env, max_lights=1)
    (light,) = split.lights
    baked = bake(plane, 2, "shadowed", 256)
    albedo = np.array([0.9, 0.6, 0.3])
    ctrl = add_sh_mesh(plotter, baked, split.residual.project(2), lights=split.lights, path=path)
    ctrl.set_display(albedo=tuple(albedo), exposure=-2.5, operator="linear", gamma=1.0)
    set_view(plotter, baked, "+y")
    gpu = gpu_matches_cpu(plotter, ctrl)
    sun = light.irradiance * SUN[1]
    assert (sun > 5 * np.pi * 0.5).all()  # the direct term is most of the picture
    expected = 255 * 2.0**-2.5 * albedo * (np.pi * 0.5 + sun) / np.pi
    assert expected.max() < 240  # no clipping
    h, w = gpu.shape[:2]
    middle = gpu[h // 3 : 2 * h // 3, w // 3 : 2 * w // 3].reshape(-1, 3).astype(float)
    # one grey level: the 8-bit rounding (llvmpipe: within 0.1 of the closed form)
    np.testing.assert_allclose(middle, np.broadcast_to(expected, middle.shape), atol=1)


def test_the_error_view_against_a_reference_of_the_model_itself_and_of_twice_it(
    plotter, hybrid_scene
):
    baked, _, split = hybrid_scene
    ctrl = add_sh_mesh(plotter, baked, split.residual.project(4), lights=split.lights)
    exact = ctrl.model_irradiance()
    ids = np.arange(baked.n_points)
    same = ReferenceIrradiance(ids, exact, np.zeros_like(exact), 1)
    ctrl.update(state=ctrl.state.replace(mode="error"), reference=same)
    assert np.allclose(ctrl.errors(), 0.0)
    twice = ReferenceIrradiance(ids, 2 * exact, np.zeros_like(exact), 1)
    ctrl.set_reference(twice)
    expected = exact.mean(axis=1) / (2 * exact.mean())  # |E - 2E| / mean(2E)
    np.testing.assert_allclose(ctrl.errors(), expected, rtol=1e-6)
    set_view(plotter, baked, "iso")
    assert shot(plotter).mean() > 5  # the CPU error actor is drawn
    ctrl.clear_reference()
    assert ctrl.mode == "sh_ao"


def test_the_error_view_needs_a_reference_of_every_vertex(plotter, hybrid_scene):
    baked, _, split = hybrid_scene
    ctrl = add_sh_mesh(plotter, baked, split.residual.project(4))
    with pytest.raises(ValueError, match="needs a reference"):
        ctrl.set_display(mode="error")
    part = ReferenceIrradiance(np.arange(3), np.ones((3, 3)), np.zeros((3, 3)), 4)
    with pytest.raises(ValueError, match="covers 3 vertices"):
        ctrl.update(state=ctrl.state.replace(mode="error"), reference=part)
    assert ctrl.mode == "sh_ao"
    with pytest.raises(ValueError, match="DirectionalLight"):
        ctrl.set_lights(("sun",))


@pytest.mark.slow
def test_under_a_sun_the_hybrid_error_is_a_fraction_of_pure_sh(hybrid_scene):
    """Against the SH-free reference (independent: MIS Monte Carlo), shadowed bakes."""
    baked, env, split = hybrid_scene
    ids = np.arange(0, baked.n_points, 8)
    ref = reference_irradiance(baked, env, rays=2048, seed=3, vertices=ids)
    shadows = LightShadows(baked, samples=32)
    visibility = shadows.visibility(split.lights)
    state = DisplayState(lmax=4)
    pure = model_irradiance(baked, env.project(4), state)[ids]
    lit = ObjectLight(split.residual.project(4), split.lights, visibility)
    hybrid = model_irradiance(baked, lit, state)
    pure_error = relative_error(pure, ref).mean()
    hybrid_error = relative_error(hybrid[ids], ref).mean()
    assert hybrid_error < 0.03
    assert pure_error > 2.5 * hybrid_error
    shadows.close()


def test_a_lamp_light_turns_with_the_environment_like_the_sh(plotter, hybrid_scene):
    """Turning object and environment together changes nothing (lights included)."""
    baked, env, split = hybrid_scene
    R = axis_rotation("y", 0.9)
    ctrl = add_sh_mesh(plotter, baked, split.residual.project(4), lights=split.lights)
    set_view(plotter, baked, "iso")
    before = ctrl.model_irradiance()
    turned = split.rotated(R)
    ctrl.update(light=turned.residual.project(4), lights=turned.lights, rotation=R)
    np.testing.assert_allclose(ctrl.model_irradiance(), before, rtol=2e-3, atol=1e-3)
    assert isinstance(turned.lights[0], DirectionalLight)
