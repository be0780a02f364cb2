"""Shadows of extracted lights: cone sampling and disc-over-floor visibility (closed forms)."""

import numpy as np
import pytest

from shvis.bake.light_visibility import light_irradiance, light_visibility
from shvis.lighting.lights import DirectionalLight, cone_directions
from shvis.mesh import generate as G


def test_cone_directions_cover_the_disc_with_equal_solid_angle():
    d = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
    r = np.radians(10.0)
    dirs = cone_directions(d, r, 4096)
    cos = dirs @ d
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0, atol=1e-12)
    assert cos.min() >= np.cos(r) - 1e-12
    a = r / 2  # fraction inside half the angle: (1 - cos a) / (1 - cos r)
    assert (cos >= np.cos(a)).mean() == pytest.approx((1 - np.cos(a)) / (1 - np.cos(r)), abs=2e-3)
    mean = dirs.mean(axis=0)
    assert np.degrees(np.arccos(mean @ d / np.linalg.norm(mean))) < 0.05


def grey(visibility):
    """A light of one colour sees the same in every channel: the channels, as one."""
    np.testing.assert_array_equal(visibility, visibility[..., :1].repeat(3, axis=-1))
    return visibility[..., 0]


def vertex_at(mesh, point):
    return int(np.argmin(np.linalg.norm(np.asarray(mesh.points) - point, axis=1)))


def test_a_disc_shadows_the_floor_under_it_with_a_half_penumbra_under_its_edge():
    mesh, origin = G.disc_scene(45.0)  # disc of radius 1 at height 1 over a 4 x 4 floor
    corner = vertex_at(mesh, (2.0, 0.0, 2.0))
    edge = vertex_at(mesh, (1.0, 0.0, 0.0))  # straight under the disc's rim
    assert np.allclose(mesh.points[edge], (1.0, 0.0, 0.0))
    up_small = DirectionalLight(np.array([0.0, 1.0, 0.0]), np.radians(0.5), np.ones(3))
    up_wide = DirectionalLight(np.array([0.0, 1.0, 0.0]), np.radians(10.0), np.ones(3))
    v = grey(light_visibility(mesh, [up_small, up_wide], samples=256))
    # umbra; open floor: the disc's mean cosine (1 + cos r) / 2 (uniform in cos over the cap)
    assert v[origin, 0] == 0.0
    assert v[corner, 0] == pytest.approx((1 + np.cos(np.radians(0.5))) / 2, abs=1e-9)
    assert v[edge, 1] == pytest.approx(0.5, abs=0.08)  # half the sun behind the rim
    disc_points = np.flatnonzero(np.asarray(mesh.point_data["part_id"]) == 1)
    assert (v[disc_points] == 0).all()  # the disc faces down, away from the light
    # a low sun (60 deg from the zenith) moves the shadow off the origin: C = cos 60
    low = DirectionalLight(np.array([np.sin(np.pi / 3), np.cos(np.pi / 3), 0.0]), 0.01, np.ones(3))
    assert grey(light_visibility(mesh, [low]))[origin, 0] == pytest.approx(0.5, abs=1e-3)


def test_a_disc_straddling_the_horizon_is_weighed_by_the_cosine_of_its_visible_part():
    """A disc of radius r centred on the horizon of an open floor: the upper half is seen,
    and C is the mean of max(0, n . w) over the whole disc = (2 / 3 pi) sin r (small r)."""
    mesh, _ = G.disc_scene(45.0)
    corner = vertex_at(mesh, (2.0, 0.0, 2.0))  # the disc is far off the horizon from here
    r = np.radians(4.0)
    light = DirectionalLight(np.array([-1.0, 0.0, -1.0]) / np.sqrt(2.0), r, np.ones(3))
    c = grey(light_visibility(mesh, [light], samples=4096))[corner, 0]
    assert c == pytest.approx(2 / (3 * np.pi) * np.sin(r), rel=0.02)
    below = DirectionalLight(np.array([-np.cos(r / 2), -np.sin(r / 2), 0.0]), r, np.ones(3))
    assert grey(light_visibility(mesh, [below], samples=4096))[corner, 0] > 0  # its top still shows


def test_light_irradiance_is_the_irradiance_times_the_cosine_visibility():
    light = DirectionalLight(np.array([0.0, 0.8, 0.6]), 0.01, np.array([2.0, 1.0, 0.5]))
    other = DirectionalLight(np.array([1.0, 0.0, 0.0]), 0.01, np.array([0.0, 4.0, 0.0]))
    visibility = np.array([[0.8, 0.0], [0.0, 0.25], [0.5, 0.5]])[:, :, None].repeat(3, axis=2)
    got = light_irradiance([light, other], visibility)
    np.testing.assert_allclose(got, [[1.6, 0.8, 0.4], [0, 1, 0], [1, 2.5, 0.25]], atol=1e-12)
    assert light_irradiance([], np.zeros((2, 0, 3))).shape == (2, 3)


def coloured_sky_light():
    """A broad light whose colour varies: a red cap and a blue cap side by side, as texels."""
    from shvis.lighting import synthetic as S
    from shvis.lighting.lights import extract_lights

    sky = (
        S.constant(0.05)
        + S.cap((0.3, 1.0, 0.1), 12.0, (40.0, 4.0, 1.0))
        + S.cap((-0.4, 1.0, -0.2), 12.0, (1.0, 6.0, 50.0))
    )
    (light,) = extract_lights(sky.to_environment(256), max_lights=1).lights
    return light


def test_an_unblocked_vertex_gets_the_exact_unshadowed_value():
    """The visibility's complement as control variate: on a convex mesh no ray is blocked,
    so every channel equals the closed-form cosine factor -- no ray noise at all."""
    from shvis.mesh import prepare_mesh

    sphere = prepare_mesh(__import__("pyvista").Sphere(theta_resolution=40, phi_resolution=40))
    light = coloured_sky_light()
    got = light_visibility(sphere, [light], samples=16)[:, 0, :]
    exact = light.cosine_factor(np.asarray(sphere.point_data["Normals"]))
    np.testing.assert_allclose(got, exact, rtol=0, atol=1e-12)


def test_each_channel_is_the_brute_force_sum_over_the_light_s_texels():
    """Against every texel of a two-colour light traced with Embree: the red half hidden
    behind the blob shadows red, the blue one blue, and each channel matches its own sum."""
    from shvis.mesh.rays import RayScene, bbox_diagonal, surface_origins

    mesh = G.demo_scene(3000)
    light = coloured_sky_light()
    ids = np.random.default_rng(1).choice(mesh.n_points, 60, replace=False)
    got = light_visibility(mesh, [light], vertices=ids)[:, 0, :]
    points = np.asarray(mesh.points, float)
    normals = np.asarray(mesh.point_data["Normals"], float)[ids]
    origins = surface_origins(points[ids], normals, 1e-4, bbox_diagonal(points))
    scene = RayScene(points, np.asarray(mesh.regular_faces))
    want = np.zeros((len(ids), 3))
    for i in range(len(ids)):
        cosine = np.maximum(light.texel_dirs @ normals[i], 0.0)
        up = cosine > 0
        free = ~scene.occluded(np.repeat(origins[i : i + 1], up.sum(), 0), light.texel_dirs[up])
        want[i] = (light.texel_channels[up] * (cosine[up] * free)[:, None]).sum(axis=0)
    scene.close()
    assert np.abs(got - want).max() < 0.05  # a few of 256 stratified rays at a penumbra
    assert np.abs((got - want).mean(axis=0)).max() < 0.005  # unbiased per channel
    assert np.ptp(want[:, 0] / np.maximum(want[:, 2], 1e-9)) > 0.5  # the colours do differ
