"""The SH-free Monte Carlo reference against closed forms and an every-texel sum."""

import numpy as np
import pytest
import pyvista as pv

from shvis.accuracy.reference import reference_irradiance
from shvis.lighting.environment import Environment
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.mesh import generate as G
from shvis.mesh import prepare_mesh

SKY = np.array([1.0, 2.0, 3.0])


def constant_sky(width=64):
    return Environment.from_array(np.broadcast_to(SKY, (width // 2, width, 3)).copy(), "latlong")


def disc_sky(direction, radius_deg, radiance=1000.0, width=1024):
    """Black but for a disc of texels (centre within ``radius``) of radiance ``radiance``."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    centres = latlong_directions(width // 2, width)
    inside = centres @ d > np.cos(np.radians(radius_deg))
    data = np.zeros((width // 2, width, 3))
    data[inside] = radiance
    return Environment.from_array(data, "latlong"), d


def every_texel_sum(env, normal):
    """sum_t L_t Omega_t max(0, n . w_t): the unoccluded irradiance of the texel map."""
    h, w = env.data.shape[:2]
    dirs = latlong_directions(h, w).reshape(-1, 3)
    omega = np.repeat(latlong_row_solid_angles(h, w), w)
    cos = np.maximum(dirs @ normal, 0.0)
    return (env.data.reshape(-1, 3) * (omega * cos)[:, None]).sum(axis=0)


def lone_plane():
    mesh = prepare_mesh(pv.Plane(i_resolution=2, j_resolution=2, direction=(0, 1, 0)))
    centre = int(np.argmin(np.linalg.norm(mesh.points, axis=1)))
    return mesh, centre


def test_constant_sky_on_an_open_plane_is_pi_times_the_radiance():
    mesh, v = lone_plane()
    ref = reference_irradiance(mesh, constant_sky(), rays=4096, seed=1, vertices=[v])
    assert np.all(np.abs(ref.irradiance[0] - np.pi * SKY) < 4 * ref.stderr[0] + 1e-9)
    assert np.all(ref.stderr[0] < 0.02 * np.pi * SKY)


def test_constant_sky_beside_a_wall_is_pi_times_ao():
    """A tall wall hides half the hemisphere: AO = 1/2, E = pi L / 2 (up to O(1/extent))."""
    mesh, v = G.wall_scene()
    ref = reference_irradiance(mesh, constant_sky(), rays=8192, seed=2, vertices=[v], offset=1e-6)
    expected = np.pi * SKY / 2
    assert np.all(np.abs(ref.irradiance[0] - expected) < 4 * ref.stderr[0] + 2e-3 * expected)


def test_a_sun_disc_gives_its_analytic_irradiance_and_none_behind_the_wall():
    mesh, v = lone_plane()
    env, d = disc_sky((-0.5, 0.7, 0.3), 3.0)
    ref = reference_irradiance(mesh, env, rays=2048, seed=3, vertices=[v])
    exact = every_texel_sum(env, np.array([0.0, 1.0, 0.0]))
    assert np.all(np.abs(ref.irradiance[0] - exact) < 4 * ref.stderr[0] + 1e-6 * exact)
    # the texel disc against the round one: pi L sin^2 r cos(theta), to its rim's texels
    analytic = np.pi * 1000.0 * np.sin(np.radians(3.0)) ** 2 * d[1]
    assert ref.irradiance[0, 0] == pytest.approx(analytic, rel=0.03)
    # luminance sampling finds the sun: the error bar is a small fraction of the value
    assert ref.stderr[0, 0] < 0.01 * exact[0]
    # behind a wall (the sun at +x) a floor vertex sees nothing of it
    wall, w = G.wall_scene()
    behind, _ = disc_sky((0.5, 0.7, 0.3), 3.0)
    shaded = reference_irradiance(wall, behind, rays=2048, seed=4, vertices=[w], offset=1e-6)
    assert np.all(shaded.irradiance[0] < 1e-3 * exact)


def test_error_bars_shrink_as_one_over_root_n_and_the_seed_fixes_the_estimate():
    mesh, v = lone_plane()
    env = constant_sky()
    small = reference_irradiance(mesh, env, rays=256, seed=5, vertices=[v])
    large = reference_irradiance(mesh, env, rays=16384, seed=5, vertices=[v])
    ratio = small.stderr[0] / large.stderr[0]
    np.testing.assert_allclose(ratio, 8.0, rtol=0.25)  # sqrt(16384 / 256)
    again = reference_irradiance(mesh, env, rays=256, seed=5, vertices=[v])
    np.testing.assert_array_equal(again.irradiance, small.irradiance)
    other = reference_irradiance(mesh, env, rays=256, seed=6, vertices=[v])
    assert np.any(other.irradiance != small.irradiance)


@pytest.mark.parametrize("lamp", [False, True])
def test_the_reported_standard_error_is_the_spread_over_independent_seeds(lamp):
    """Absolute calibration: 64 seeds at 122 vertices of a blob with cavities under the sun
    sky (and a near lamp): per vertex and channel, the RMS over seeds of the reported
    standard error against the standard deviation of the 64 estimates (the oracle: the
    estimates' own spread). Their ratio's RMS over vertices is 1 within 10 % (a ratio from
    64 seeds alone is good to about 9 %; 366 of them average that out)."""
    from shvis.lighting import synthetic as S
    from shvis.lighting.local import SphereLight

    mesh = G.blob(2000, seed=1)
    env = S.sun_sky().to_environment(128)
    lights = [SphereLight([1.6, 1.2, 0.4], 0.3, [60.0, 50.0, 40.0])] if lamp else []
    ids = np.arange(0, mesh.n_points, 16)
    runs = [
        reference_irradiance(mesh, env, rays=64, seed=seed, vertices=ids, lights=lights)
        for seed in range(64)
    ]
    estimates = np.stack([r.irradiance for r in runs])
    observed = estimates.std(axis=0, ddof=1)
    reported = np.sqrt(np.mean(np.stack([r.stderr for r in runs]) ** 2, axis=0))
    assert observed.min() > 0  # every vertex is noisy: the ratio is defined everywhere
    ratio = np.sqrt(np.mean((reported / observed) ** 2))
    assert ratio == pytest.approx(1.0, abs=0.1)


def test_with_shadows_it_agrees_with_the_every_texel_sum_on_the_demo_scene():
    """Under the sun sky, cast shadows included: MIS against one Embree ray per texel."""
    from shvis.bench.hybrid import every_texel_irradiance
    from shvis.lighting import synthetic as S

    mesh = G.demo_scene()
    env = S.sun_sky().to_environment(256)
    vertices = np.random.default_rng(0).choice(mesh.n_points, 6, replace=False)
    exact = every_texel_irradiance(mesh, env, vertices)
    ref = reference_irradiance(mesh, env, rays=4096, seed=7, vertices=vertices)
    # texel-centre vs in-texel visibility and cosine differ by O(texel) at shadow edges
    assert np.all(np.abs(ref.irradiance - exact) < 4 * ref.stderr + 0.01 * exact.mean())


def test_placed_references_trace_each_mesh_in_its_own_frame_with_one_progress_count():
    from shvis.accuracy.reference import Placement, placed_references
    from shvis.lighting.local import SphereLight
    from shvis.sh.euler import euler_yaw_pitch_roll

    env, _ = disc_sky([0.3, 1.0, 0.2], 10.0, width=256)
    mesh, _ = lone_plane()
    R, t = euler_yaw_pitch_roll(40.0, 20.0, 0.0), np.array([0.5, -1.0, 2.0])
    lamp = SphereLight([1.0, 2.0, 0.5], 0.2, [50.0] * 3)
    seen = []
    placed = [Placement(mesh, np.eye(3), np.zeros(3)), Placement(mesh, R, t)]
    first, second = placed_references(
        placed, env, rays=64, lights=[lamp], progress=lambda d, n: seen.append((d, n))
    )
    alone = reference_irradiance(mesh, env, rays=64, lights=[lamp])
    np.testing.assert_array_equal(first.irradiance, alone.irradiance)
    moved = reference_irradiance(
        mesh, env.rotated(R.T), rays=64, lights=[lamp.transformed(R.T, -R.T @ t)]
    )
    np.testing.assert_array_equal(second.irradiance, moved.irradiance)
    assert seen[-1] == (2 * mesh.n_points, 2 * mesh.n_points)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
