"""Transfer, AO and bent normals against closed forms and Monte Carlo error bars."""

import numpy as np
import pytest
import pyvista as pv

from shvis.bake import BakeCancelled, bake
from shvis.bake.ray_plan import vertex_rays
from shvis.mesh import generate as G
from shvis.mesh import prepare_mesh
from shvis.sh import clamped_cosine_zh, eval_basis, n_coeffs, rotate_zonal
from shvis.sh.sampling import sample_sphere
from shvis.shading.shade import shade

RAYS = 4096  # per vertex in the analytic cases: stratified error well below 1e-2


def sphere(res=60):
    return prepare_mesh(pv.Sphere(theta_resolution=res, phi_resolution=res))


def test_unshadowed_closed_form_matches_high_n_monte_carlo():
    """(1/pi) int max(0, n.w) Y_i(w) dw by 200k uniform samples, within 4 sigma."""
    n = np.array([0.3, -0.5, 0.81])
    n /= np.linalg.norm(n)
    t = rotate_zonal(clamped_cosine_zh(4), n) / np.pi
    d, w = sample_sphere("uniform", 200_000, seed=1)
    samples = 4 * np.pi * np.maximum(0, d @ n)[:, None] * eval_basis(d, 4) / np.pi
    est, sigma = samples.mean(axis=0), samples.std(axis=0) / np.sqrt(len(d))
    assert np.all(np.abs(est - t) < 4 * sigma)


def test_unshadowed_bake_is_the_closed_form():
    mesh = sphere()
    baked = bake(mesh, 6, "unshadowed")
    normals = np.asarray(mesh.point_data["Normals"])
    expected = eval_basis(normals, 6) * np.repeat(
        np.sqrt(4 * np.pi / (2 * np.arange(7) + 1)) * clamped_cosine_zh(6), 2 * np.arange(7) + 1
    )
    np.testing.assert_allclose(baked["sh_transfer"], expected / np.pi, atol=1e-6)
    assert np.all(baked["ao"] == 1)


def test_convex_shape_has_full_ao_and_shadowed_equals_unshadowed():
    mesh = sphere(40)
    shadowed = bake(mesh, 4, "shadowed", 1024)
    unshadowed = bake(mesh, 4, "unshadowed")
    assert np.all(shadowed["ao"] == 1.0)
    # jittered stratified sampling: error ~ N^-3/4 (0.55 % of T_0 at N = 1024); allow 4x
    err = np.abs(shadowed["sh_transfer"] - unshadowed["sh_transfer"]).max()
    assert err < 4 * 1024**-0.75 * unshadowed["sh_transfer"][:, 0].max()


def test_wall_ao_and_bent_normal_tilt():
    mesh, v = G.wall_scene()
    baked = bake(mesh, 2, "shadowed", RAYS, offset=1e-6)
    # MC: AO is a mean of Bernoulli(1/2): sigma = 0.5 / sqrt(N); wall finite: +- 1e-3
    assert baked["ao"][v] == pytest.approx(0.5, abs=4 * 0.5 / np.sqrt(RAYS) + 1e-3)
    bent = baked["bent_normal"][v]
    tilt = np.degrees(np.arctan2(-bent[0], bent[1]))  # away from the wall (-x)
    assert tilt == pytest.approx(np.degrees(np.arctan(2 / np.pi)), abs=1.0)


def test_bowl_bottom_sees_a_45_degree_cone():
    mesh, v = G.bowl_scene()
    baked = bake(mesh, 2, "shadowed", RAYS, offset=1e-6)
    assert baked["ao"][v] == pytest.approx(0.5, abs=4 * 0.5 / np.sqrt(RAYS) + 5e-3)


def test_disc_over_plane():
    mesh, v = G.disc_scene(45.0)
    baked = bake(mesh, 2, "shadowed", RAYS, offset=1e-6)
    assert baked["ao"][v] == pytest.approx(0.5, abs=4 * 0.5 / np.sqrt(RAYS) + 5e-3)
    mesh30, v30 = G.disc_scene(30.0)
    ao30 = bake(mesh30, 2, "shadowed", RAYS, offset=1e-6)["ao"][v30]
    assert ao30 == pytest.approx(np.cos(np.radians(30)) ** 2, abs=4 * 0.5 / np.sqrt(RAYS) + 5e-3)


def test_constant_light_reproduces_ao_through_t0():
    mesh = G.blob(3000, seed=1)
    baked = bake(mesh, 3, "shadowed", 256)
    light = np.zeros((n_coeffs(3), 3))
    light[0] = np.sqrt(4 * np.pi)  # L = 1 everywhere
    np.testing.assert_allclose(shade(baked, light)[:, 0], baked["ao"], atol=1e-5)


def test_error_converges_with_rays():
    """AO error at the wall vertex over seeds: stratified beats N^-1/2."""
    mesh, v = G.wall_scene()
    ns = [16, 64, 256, 1024]
    rms = []
    for n in ns:
        errs = [bake(mesh, 1, "shadowed", n, seed=s, offset=1e-6)["ao"][v] - 0.5 for s in range(8)]
        rms.append(np.sqrt(np.mean(np.square(errs))) + 1e-4)
    slope = np.polyfit(np.log(ns), np.log(rms), 1)[0]
    assert slope < -0.5


def test_interreflection_adds_light_only_where_occluded():
    mesh, v = G.bowl_scene(resolution=60)
    shadowed = bake(mesh, 2, "shadowed", 256, offset=1e-6)
    bounced = bake(mesh, 2, "interreflected", 256, offset=1e-6, albedo=0.5)
    gain = bounced["sh_transfer"][:, 0] - shadowed["sh_transfer"][:, 0]
    assert gain[v] > 0 and np.all(gain >= -1e-6)
    # on the convex sphere there is nothing to bounce from
    s = sphere(30)
    np.testing.assert_allclose(
        bake(s, 2, "interreflected", 64)["sh_transfer"],
        bake(s, 2, "shadowed", 64)["sh_transfer"],
        atol=1e-6,
    )


def test_threads_and_chunks_do_not_change_the_result(monkeypatch):
    import shvis.bake.ray_plan as T

    mesh = G.blob(3000, seed=2)
    a = bake(mesh, 2, "shadowed", 64, threads=1)
    assert T.chunk_size(64) >= 3000  # one chunk at the default size
    monkeypatch.setattr(T, "CHUNK_RAYS", 64 * 37)  # chunks of 37 vertices
    assert T.chunk_size(64) == 37
    b = bake(mesh, 2, "shadowed", 64, threads=3)
    np.testing.assert_array_equal(a["sh_transfer"], b["sh_transfer"])
    np.testing.assert_array_equal(a["ao"], b["ao"])
    c = bake(mesh, 2, "shadowed", 64, seed=1, threads=1)
    assert np.abs(c["ao"] - a["ao"]).max() > 0.01  # the seed does change the rays


def test_rotated_local_sums_equal_the_basis_at_every_ray():
    """T = D(R_v) t_local equals (1/N) sum_k V_k Y(w_k) over the bake's own turned rays.

    Plain; the complement's is the closed form less (1/N) sum_k (1 - V_k) Y(w_k).
    """
    from shvis.bake.ray_plan import RayPlan, hemisphere_scene
    from shvis.bake.settings import BakeSettings

    mesh = G.blob(2000, seed=4)
    for scheme in ("stratified", "fibonacci"):
        baked = bake(mesh, 6, "shadowed", 128, seed=3, scheme=scheme, estimator="plain")
        complement = bake(mesh, 6, "shadowed", 128, seed=3, scheme=scheme)
        plan = RayPlan.of_mesh(mesh, BakeSettings(6, "shadowed", 128, 3, scheme))
        scene = hemisphere_scene(plan.points, np.asarray(mesh.regular_faces))
        idx, origins, dirs = plan.rays(0)
        flat = dirs.reshape(-1, 3).astype(np.float64)
        repeated = np.repeat(origins, plan.n_rays, axis=0)
        np.testing.assert_array_equal(plan.ray_origins(origins), repeated)
        assert not dirs.reshape(-1, 3).flags.c_contiguous  # the bake's component-major view
        visible = ~scene.occluded(repeated, np.ascontiguousarray(flat))
        np.testing.assert_array_equal(  # Embree reads the strided view as the copy
            visible, ~scene.occluded(plan.ray_origins(origins), dirs.reshape(-1, 3))
        )
        scene.close()
        per_ray = eval_basis(flat, 6) * visible[:, None]
        expected = per_ray.reshape(len(idx), plan.n_rays, -1).mean(axis=1)
        np.testing.assert_allclose(baked["sh_transfer"][idx], expected, atol=2e-7)
        normals = plan.normals[idx]
        removed = (eval_basis(flat, 6) * ~visible[:, None]).reshape(len(idx), plan.n_rays, -1)
        closed = rotate_zonal(clamped_cosine_zh(6), normals) / np.pi
        np.testing.assert_allclose(
            complement["sh_transfer"][idx], closed - removed.mean(axis=1), atol=2e-7
        )
        # every ray is a unit vector of the cosine lobe about its normal
        assert np.all(np.einsum("crk,ck->cr", dirs, normals) > -1e-6)
        np.testing.assert_allclose(np.linalg.norm(dirs, axis=2), 1.0, atol=1e-6)


def test_a_lower_lmax_bake_is_a_truncation_of_a_higher_one():
    mesh = G.blob(2000, seed=5)
    high = bake(mesh, 6, "shadowed", 64, seed=2)
    low = bake(mesh, 2, "shadowed", 64, seed=2)
    np.testing.assert_allclose(low["sh_transfer"], high["sh_transfer"][:, :9], atol=2e-7)
    np.testing.assert_array_equal(low["ao"], high["ao"])


def spherical_cavity(cap_degrees=60.0, res=90):
    """A sphere with a cap cut away around +Z, normals facing in; f = opening's share."""
    full = pv.Sphere(radius=1.0, theta_resolution=res, phi_resolution=res)
    centres = full.cell_centers().points
    keep = np.flatnonzero(centres[:, 2] < np.cos(np.radians(cap_degrees)))
    shell = full.extract_cells(keep).extract_surface(algorithm="dataset_surface").triangulate()
    shell.point_data.clear()
    pts = np.asarray(shell.points)
    shell.point_data["Normals"] = -pts / np.linalg.norm(pts, axis=1)[:, None]
    f = 1.0 - shell.area / full.area  # form factor of the opening from any inner point
    return shell, f


def test_interreflection_magnitude_in_a_spherical_cavity():
    """Inside a sphere every point sees any region with form factor area / sphere area,
    so under a constant sky AO = f, one bounce adds rho f (1 - f), b bounces the
    geometric series f sum_k (rho (1 - f))^k (the faceted mesh's own areas give f)."""
    shell, f = spherical_cavity()
    rays, rho = 1024, 0.6
    constant = np.zeros((9, 1))
    constant[0] = np.sqrt(4 * np.pi)  # radiance 1 everywhere
    ao = bake(shell, 2, "shadowed", rays, scheme="fibonacci", offset=1e-5)["ao"]
    noise = np.sqrt(f * (1 - f) / rays)  # per vertex (Fibonacci does better)
    assert abs(float(np.mean(ao)) - f) < 0.01 * f + 3 * noise / np.sqrt(len(ao))
    for bounces in (1, 3):
        baked = bake(
            shell,
            2,
            "interreflected",
            rays,
            scheme="fibonacci",
            offset=1e-5,
            bounces=bounces,
            albedo=rho,
        )
        radiance = shade(baked, constant, ao_exponent=0.0)[:, 0]
        expected = f * sum((rho * (1 - f)) ** k for k in range(bounces + 1))
        assert abs(float(np.mean(radiance)) - expected) < 0.005 * expected
        assert np.percentile(np.abs(radiance - expected), 90) < 0.03 * expected


def test_progress_and_cancel():
    mesh = G.blob(5000, seed=2)
    seen = []
    bake(mesh, 2, "shadowed", 64, progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (mesh.n_points, mesh.n_points)
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) > 1

    with pytest.raises(BakeCancelled):
        bake(mesh, 2, "shadowed", 64, cancel=cancel)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"mode": "fancy"}, "mode must be"),
        ({"rays": 0}, "rays must be"),
        ({"lmax": -1}, "lmax"),
        ({"scheme": "halton"}, "scheme must be"),
    ],
)
def test_bad_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        bake(sphere(10), **kwargs)


def test_mesh_without_normals():
    bare = pv.Sphere()
    bare.point_data.clear()
    with pytest.raises(ValueError, match="Normals"):
        bake(bare, 2)


def test_vertex_rays_are_the_bakes_own_rays():
    mesh, v = G.wall_scene()
    for estimator in ("plain", "complement"):
        baked = bake(mesh, 2, "shadowed", 256, offset=1e-6, seed=3, estimator=estimator)
        dirs, blocked, bent = vertex_rays(baked, v)
        assert len(dirs) == 256
        assert np.mean(~blocked) == pytest.approx(float(baked["ao"][v]), abs=1e-6)
        if estimator == "plain":
            mean = (dirs[~blocked]).sum(axis=0)
        else:  # the unoccluded cosine-weighted mean (2/3) n, less the blocked rays' share
            mean = 2 / 3 * 256 * mesh.point_data["Normals"][v] - dirs[blocked].sum(axis=0)
        np.testing.assert_allclose(mean / np.linalg.norm(mean), bent, atol=1e-5)
