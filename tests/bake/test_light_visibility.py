"""Shadows of extracted lights: cone sampling and disc-over-floor visibility (closed forms)."""

import numpy as np
import pytest

from shvis.bake.light_visibility import cone_directions, light_irradiance, light_visibility
from shvis.lighting.lights import DirectionalLight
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


def vertex_at(mesh, point):
    return int(np.argmin(np.linalg.norm(np.asarray(mesh.points) - point, axis=1)))


def test_a_disc_shadows_the_floor_under_it_with_a_half_penumbra_under_its_edge():
    mesh, origin = G.disc_scene(45.0)  # disc of radius 1 at height 1 over a 4 x 4 floor
    corner = vertex_at(mesh, (2.0, 0.0, 2.0))
    edge = vertex_at(mesh, (1.0, 0.0, 0.0))  # straight under the disc's rim
    assert np.allclose(mesh.points[edge], (1.0, 0.0, 0.0))
    up_small = DirectionalLight(np.array([0.0, 1.0, 0.0]), np.radians(0.5), np.ones(3))
    up_wide = DirectionalLight(np.array([0.0, 1.0, 0.0]), np.radians(10.0), np.ones(3))
    v = light_visibility(mesh, [up_small, up_wide], samples=256)
    # umbra; open floor: the disc's mean cosine (1 + cos r) / 2 (uniform in cos over the cap)
    assert v[origin, 0] == 0.0
    assert v[corner, 0] == pytest.approx((1 + np.cos(np.radians(0.5))) / 2, abs=1e-9)
    assert v[edge, 1] == pytest.approx(0.5, abs=0.08)  # half the sun behind the rim
    disc_points = np.flatnonzero(np.asarray(mesh.point_data["part_id"]) == 1)
    assert (v[disc_points] == 0).all()  # the disc faces down, away from the light
    # a low sun (60 deg from the zenith) moves the shadow off the origin: C = cos 60
    low = DirectionalLight(np.array([np.sin(np.pi / 3), np.cos(np.pi / 3), 0.0]), 0.01, np.ones(3))
    assert light_visibility(mesh, [low])[origin, 0] == pytest.approx(0.5, abs=1e-3)


def test_a_disc_straddling_the_horizon_is_weighed_by_the_cosine_of_its_visible_part():
    """A disc of radius r centred on the horizon of an open floor: the upper half is seen,
    and C is the mean of max(0, n . w) over the whole disc = (2 / 3 pi) sin r (small r)."""
    mesh, _ = G.disc_scene(45.0)
    corner = vertex_at(mesh, (2.0, 0.0, 2.0))  # the disc is far off the horizon from here
    r = np.radians(4.0)
    light = DirectionalLight(np.array([-1.0, 0.0, -1.0]) / np.sqrt(2.0), r, np.ones(3))
    c = light_visibility(mesh, [light], samples=4096)[corner, 0]
    assert c == pytest.approx(2 / (3 * np.pi) * np.sin(r), rel=0.02)
    below = DirectionalLight(np.array([-np.cos(r / 2), -np.sin(r / 2), 0.0]), r, np.ones(3))
    assert light_visibility(mesh, [below], samples=4096)[corner, 0] > 0  # its top still shows


def test_light_irradiance_is_the_irradiance_times_the_cosine_visibility():
    light = DirectionalLight(np.array([0.0, 0.8, 0.6]), 0.01, np.array([2.0, 1.0, 0.5]))
    other = DirectionalLight(np.array([1.0, 0.0, 0.0]), 0.01, np.array([0.0, 4.0, 0.0]))
    got = light_irradiance([light, other], np.array([[0.8, 0.0], [0.0, 0.25], [0.5, 0.5]]))
    np.testing.assert_allclose(got, [[1.6, 0.8, 0.4], [0, 1, 0], [1, 2.5, 0.25]], atol=1e-12)
    assert light_irradiance([], np.zeros((2, 0))).shape == (2, 3)
