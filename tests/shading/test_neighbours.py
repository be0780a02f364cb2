"""Per-object local environments by ray-cast cube maps, against closed forms."""

import numpy as np
import pytest
import pyvista as pv
from scipy.spatial.transform import Rotation

from shvis.bake import bake
from shvis.lighting.local import SphereLight
from shvis.mesh import prepare_mesh
from shvis.sh import clamped_cosine_zh, n_coeffs, rotate_zonal
from shvis.shading.neighbours import Body, local_environment, local_environments

LMAX = 8


def sphere(radius, res=80):
    mesh = pv.Sphere(radius=radius, theta_resolution=res, phi_resolution=res)
    return bake(prepare_mesh(mesh), lmax=LMAX, mode="unshadowed")


def constant_sky(radiance=1.0):
    far = np.zeros((n_coeffs(LMAX), 3))
    far[0] = np.sqrt(4 * np.pi) * radiance
    return far


def irradiance(light, normals):
    """``E(n) = sum_i A_i L_i Y_i(n)`` (the clamped-cosine convolution), channel 0."""
    return rotate_zonal(clamped_cosine_zh(LMAX), np.asarray(normals, float)) @ light[:, 0]


@pytest.fixture(scope="module")
def target():
    return Body(sphere(0.05))


def cap_solid_angle(d_over_r):
    return 2 * np.pi * (1 - np.sqrt(1 - d_over_r**-2))


@pytest.mark.parametrize("d_over_r", [1.5, 2.0, 4.0])
def test_a_black_sphere_takes_its_cap_out_of_the_sky(target, d_over_r):
    black = Body(sphere(0.5), albedo=0.0, translation=[0.5 * d_over_r, 0, 0])
    change = local_environment(0, [target, black], constant_sky(), LMAX, face_size=32)
    omega = cap_solid_angle(d_over_r)
    assert change[0, 0] == pytest.approx(-omega / np.sqrt(4 * np.pi), rel=0.04)
    e_facing, e_away = irradiance(constant_sky() + change, [[1, 0, 0], [-1, 0, 0]]) / np.pi
    assert e_facing == pytest.approx(1 - d_over_r**-2, abs=0.006)  # pi L (1 - sin^2 a)
    assert e_away == pytest.approx(1.0, abs=0.002)  # the cap is below its horizon


def test_a_closer_occluder_darkens_and_a_far_one_changes_nothing(target):
    seen = []
    for d_over_r in (1.5, 2.0, 4.0, 8.0, 40.0):
        black = Body(sphere(0.5), albedo=0.0, translation=[0.5 * d_over_r, 0, 0])
        change = local_environment(0, [target, black], constant_sky(), LMAX)
        seen.append(irradiance(constant_sky() + change, [[1, 0, 0]])[0] / np.pi)
    assert np.all(np.diff(seen) > 0), seen
    assert seen[-1] == pytest.approx(1.0, abs=1e-3)  # Lambert: (r/d)^2 = 0.06 %


def test_a_white_neighbour_under_a_uniform_sky_is_invisible(target):
    # albedo 1, unshadowed: it sends back exactly the radiance 1 it hides
    white = Body(sphere(0.5), albedo=1.0, translation=[0.8, 0.1, 0])
    assert np.abs(local_environment(0, [target, white], constant_sky(), LMAX)).max() < 1e-5


def test_moving_a_body_in_its_own_frame_is_moving_it_in_the_world(target):
    """A box whose points are turned by Q^T and whose pose turns them back by Q is the same
    world box: the same change, under a light with every band (so the radiance of its hits
    must be taken in its own frame too)."""
    q = Rotation.from_euler("xyz", [30, -50, 70], degrees=True).as_matrix()
    box = pv.Box(bounds=(-0.2, 0.3, -0.1, 0.4, -0.3, 0.2), level=6)
    light = np.random.default_rng(3).normal(size=(n_coeffs(LMAX), 3)) * 0.3
    light[0] += 3.0
    plain = Body(bake(prepare_mesh(box), lmax=LMAX, mode="unshadowed"), albedo=0.7)
    plain.move(translation=[0.9, 0.2, -0.1])
    turned_mesh = box.copy()
    turned_mesh.points = np.asarray(box.points) @ q  # rows q^T p
    turned = Body(bake(prepare_mesh(turned_mesh), lmax=LMAX, mode="unshadowed"), albedo=0.7)
    turned.move(rotation=q, translation=[0.9, 0.2, -0.1])
    a = local_environment(0, [target, plain], light, LMAX)
    b = local_environment(0, [target, turned], light, LMAX)
    assert np.abs(a).max() > 0.05
    np.testing.assert_allclose(b, a, atol=2e-3 * np.abs(a).max())


def test_an_emitter_in_view_adds_its_cap(target):
    lamp = SphereLight(position=[0, 1.0, 0], radius=0.25, radiance=[10.0, 10.0, 10.0])
    change = local_environments([target], constant_sky(), LMAX, face_size=32, emitters=[lamp])[0]
    omega = cap_solid_angle(4.0)
    assert change[0, 0] == pytest.approx(9.0 * omega / np.sqrt(4 * np.pi), rel=0.05)
    e_up = irradiance(constant_sky() + change, [[0, 1, 0]])[0]
    # pi (L - 1) (r/d)^2 on top of the sky; 32^2 texels resolve a 14-degree cap to ~4 %
    assert e_up - np.pi == pytest.approx(9.0 * np.pi * 0.25**2, rel=0.05)


def test_a_window_in_view_adds_what_lamberts_formula_says(target):
    from shvis.lighting.local import RectLight

    window = RectLight([0, 1.0, 0], [0.3, 0, 0], [0, 0, 0.3], [10.0, 10.0, 10.0])  # faces down
    # its edges run along the texel grid, so coarse maps alias (7 % at 32^2): judged at 128^2
    change = local_environments([target], constant_sky(), LMAX, face_size=128, emitters=[window])
    e_up = irradiance(constant_sky() + change[0], [[0, 1, 0]])[0]
    exact = window.irradiance_at(np.zeros((1, 3)), [[0.0, 1.0, 0.0]])[0, 0]  # pi L * form factor
    assert e_up - np.pi == pytest.approx(exact * 0.9, rel=0.03)  # radiance 10 over a sky of 1
    back = RectLight([0, 1.0, 0], [0, 0, 0.3], [0.3, 0, 0], [10.0, 10.0, 10.0])  # faces up
    dark = local_environments([target], constant_sky(), LMAX, face_size=32, emitters=[back])
    assert irradiance(constant_sky() + dark[0], [[0, 1, 0]])[0] < np.pi  # its back: no light


def test_neighbour_layers_clip_the_rings_below_zero_without_a_warning():
    """What the neighbours' SH shading rings below zero is no radiance: clipped to 0, and no
    "clamped negative pixels" warning for a map nobody loaded (the fuzz met one)."""
    import warnings

    import numpy as np

    from shvis.shading.shade import neighbour_layers

    rgba = np.full((8, 16, 4), 0.25, dtype=np.float32)
    rgba[2, 3, :3] = -0.01  # a ring of the neighbour's SH
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rgb, alpha = neighbour_layers(rgba, np.eye(3))
    assert rgb.data.min() == 0.0 and rgb.data[2, 3].tolist() == [0.0, 0.0, 0.0]
    assert np.allclose(alpha.data, 0.25)
