"""Near emitters against closed forms: a sphere light's SH, its irradiance, the reference
with visibility, and the per-vertex methods converging as the light goes far."""

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.reference import reference_irradiance
from shvis.bake import bake
from shvis.lighting.environment import Environment
from shvis.lighting.irradiance import irradiance_from_sh
from shvis.lighting.local import RectLight, SphereLight, distance_weights, sampled_sh
from shvis.mesh import generate as G
from shvis.mesh import prepare_mesh

L = np.array([3.0, 2.0, 1.0])


def black(width=64):
    return Environment.from_array(np.zeros((width // 2, width, 3)), "latlong")


def test_the_sphere_seen_from_a_point_is_its_cap_and_gives_the_closed_form():
    light = SphereLight([0.0, 2.0, 0.0], 1.0, L)  # half-angle 30 degrees from the origin
    sh = light.sh_at(np.zeros((1, 3)), 12)[0]
    normal = np.array([[np.sin(0.3), np.cos(0.3), 0.0]])  # sphere wholly above the horizon
    exact = light.irradiance_at(np.zeros((1, 3)), normal)
    np.testing.assert_allclose(exact[0], np.pi * 0.25 * np.cos(0.3) * L, rtol=1e-12)
    np.testing.assert_allclose(irradiance_from_sh(sh, normal), exact, rtol=2e-3)
    # the DC term is the flux: L Omega Y00, Omega = 2 pi (1 - cos a)
    omega = 2 * np.pi * (1 - np.cos(np.pi / 6))
    np.testing.assert_allclose(sh[0], L * omega / np.sqrt(4 * np.pi), rtol=1e-12)
    with pytest.raises(ValueError, match="horizon"):
        light.irradiance_at(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="inside"):
        light.seen_from(np.array([[0.0, 2.2, 0.0]]))


def test_the_reference_sees_a_sphere_light_above_a_plane_and_not_behind_a_wall():
    plane = prepare_mesh(pv.Plane(i_resolution=2, j_resolution=2, direction=(0, 1, 0)))
    centre = int(np.argmin(np.linalg.norm(plane.points, axis=1)))
    light = SphereLight([0.3, 1.5, 0.2], 0.4, L)
    ref = reference_irradiance(plane, black(), rays=4096, seed=1, vertices=[centre], lights=[light])
    exact = light.irradiance_at(plane.points[[centre]], np.array([[0.0, 1.0, 0.0]]))[0]
    assert np.all(np.abs(ref.irradiance[0] - exact) < 4 * ref.stderr[0] + 1e-3 * exact)
    assert np.all(ref.stderr[0] < 0.02 * exact)
    mesh, v = G.wall_scene()  # a tall wall at x = 1 hides every direction with w_x > 0
    hidden = SphereLight([3.0, 1.0, 0.0], 0.5, L)
    ref = reference_irradiance(mesh, black(), rays=256, seed=2, vertices=[v], lights=[hidden])
    assert np.all(ref.irradiance[0] == 0.0)
    # in front of the wall the same light is seen
    seen = SphereLight([-3.0, 1.0, 0.0], 0.5, L)
    ref = reference_irradiance(mesh, black(), rays=256, seed=2, vertices=[v], lights=[seen])
    assert np.all(ref.irradiance[0] > 0.0)
    # a light between the vertex and the wall is seen: the wall behind it does not count
    between = SphereLight([0.6, 0.5, 0.0], 0.2, L)
    ref = reference_irradiance(
        mesh, black(), rays=1024, seed=3, vertices=[v], lights=[between], offset=1e-7
    )  # the wall makes the bounding box 2000 wide: a tiny lift
    _, d, a = between.seen_from(mesh.points[[v]])
    exact = np.pi * np.sin(a[0]) ** 2 * (0.5 / d[0]) * L  # cos theta = y / d
    assert np.all(np.abs(ref.irradiance[0] - exact) < 4 * ref.stderr[0] + 1e-3 * exact)


def test_distance_weighting_and_radiance_sampling_approach_the_truth_as_the_light_goes_far():
    """A plane lit by a sphere light above its centre: the per-vertex error of each method
    falls as d / r grows, and distance weighting beats the single point up close."""
    plane = prepare_mesh(pv.Plane(i_size=2, j_size=2, i_resolution=8, j_resolution=8,
                                  direction=(0, 1, 0)))  # fmt: skip
    baked = bake(plane, 6, "unshadowed")
    points = np.asarray(baked.points)
    normals = np.asarray(baked.point_data["Normals"])
    transfer = np.asarray(baked["sh_transfer"], np.float64)
    origin = np.zeros(3)
    samples = np.array([[x, 0.0, z] for x in (-0.7, 0.7) for z in (-0.7, 0.7)])
    errors = {"single": [], "weighted": [], "sampled": []}
    for ratio in (2.0, 5.0, 20.0):
        light = SphereLight([0.0, 0.25 * ratio, 0.0], 0.25, L)
        exact = light.irradiance_at(points, normals)
        at_origin = light.sh_at(origin[None], 6)[0]
        single = np.pi * transfer @ at_origin
        weighted = single * distance_weights(light, points, origin)[:, None]
        sampled = np.pi * np.einsum("vn,vnc->vc", transfer, sampled_sh(light, points, samples, 6))
        for name, est in (("single", single), ("weighted", weighted), ("sampled", sampled)):
            errors[name].append(np.abs(est - exact).mean() / exact.mean())
    for name, e in errors.items():
        assert e[0] > e[1] > e[2], (name, e)
    assert errors["weighted"][0] < errors["single"][0]
    # far (d = 20 r, 2.5 plane widths): every method within a few per cent; the single
    # point still misses the inverse-square fall-off across the plane
    assert errors["weighted"][-1] < 0.05 and errors["sampled"][-1] < 0.05
    assert errors["single"][-1] < 0.1


def test_a_rectangle_light_lambert_formula_its_sh_and_the_reference_agree():
    """Three independent ways to the irradiance of a square emitter above a plane: the
    polygon formula, the SH of its solid angle (grid integral), Monte Carlo on its area."""
    rect = RectLight([0.2, 1.0, -0.1], [0.3, 0.0, 0.0], [0.0, 0.0, 0.25], L)  # faces -y
    np.testing.assert_allclose(rect.normal, [0.0, -1.0, 0.0])
    plane = prepare_mesh(pv.Plane(i_resolution=2, j_resolution=2, direction=(0, 1, 0)))
    centre = int(np.argmin(np.linalg.norm(plane.points, axis=1)))
    up = np.array([[0.0, 1.0, 0.0]])
    lambert = rect.irradiance_at(plane.points[[centre]], up)[0]
    sh = rect.sh_at(plane.points[[centre]], 12)[0]
    np.testing.assert_allclose(irradiance_from_sh(sh, up)[0], lambert, rtol=5e-3)
    ref = reference_irradiance(plane, black(), rays=8192, seed=4, vertices=[centre], lights=[rect])
    assert np.all(np.abs(ref.irradiance[0] - lambert) < 4 * ref.stderr[0] + 1e-3 * lambert)
    # far away and small it is a point source: E = L A cos_s cos_e / d^2
    far = RectLight([0.0, 30.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.1], L)
    point = L * far.area / 30.0**2
    np.testing.assert_allclose(far.irradiance_at(np.zeros((1, 3)), up)[0], point, rtol=1e-4)
    # seen from behind it gives nothing
    behind = RectLight([0.0, 1.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, -0.25], L)  # faces +y
    assert np.all(behind.irradiance_at(np.zeros((1, 3)), up) == 0)
    with pytest.raises(ValueError, match="orthogonal"):
        RectLight([0, 1, 0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], L)
