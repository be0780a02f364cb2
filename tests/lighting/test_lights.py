"""Light extraction against closed forms: a disc sun on a constant sky, at the seam and
the pole, two suns, rotation, and the irradiance of lights + residual SH vs brute force."""

import numpy as np
import pytest

from shvis.lighting import synthetic as S
from shvis.lighting.frames import latlong_directions, latlong_row_solid_angles
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference
from shvis.lighting.lights import extract_lights
from shvis.sh.euler import axis_rotation

SUN_RADIANCE, SKY, RADIUS_DEG, WIDTH = 5000.0, 1.0, 2.0, 1024
TEXEL_DEG = 180.0 / (WIDTH // 2)


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def sun_map(direction, radiance=SUN_RADIANCE, radius_deg=RADIUS_DEG):
    return (S.constant(SKY) + S.cap(unit(direction), radius_deg, radiance)).to_environment(WIDTH)


def angle_deg(a, b):
    return np.degrees(np.arccos(np.clip(unit(a) @ unit(b), -1, 1)))


def cap_solid_angle(radius_deg):
    return 2 * np.pi * (1 - np.cos(np.radians(radius_deg)))


@pytest.mark.parametrize(
    "direction",
    [(0.3, 0.8, 0.5), (0.0, 0.3, -1.0), (0.0, 1.0, 0.0), (0.2, -0.9, 0.1)],
    ids=["sky", "on the seam", "zenith", "below"],
)
def test_one_disc_sun_becomes_one_light_with_its_closed_form(direction):
    split = extract_lights(sun_map(direction))
    assert len(split.lights) == 1  # the seam and the pole do not split it
    light = split.lights[0]
    assert angle_deg(light.direction, direction) < TEXEL_DEG / 2
    # what the map holds: texels whose centres are in the cap, over the sky (the map is
    # point-sampled, so near the pole whole rows of texels make the cap 11 % larger)
    h, w, _ = split.residual.data.shape
    centres = latlong_directions(h, w)
    in_cap = centres @ unit(direction) >= np.cos(np.radians(RADIUS_DEG))
    omega = np.repeat(latlong_row_solid_angles(h, w)[:, None], w, axis=1)
    want = (SUN_RADIANCE - SKY) * omega[in_cap].sum()
    np.testing.assert_allclose(light.irradiance, want, rtol=1e-3)  # a boundary texel or two
    closed_form = (SUN_RADIANCE - SKY) * cap_solid_angle(RADIUS_DEG)
    np.testing.assert_allclose(light.irradiance, closed_form, rtol=0.12)
    assert np.degrees(light.radius) == pytest.approx(RADIUS_DEG, rel=0.1)
    np.testing.assert_allclose(split.residual.data, SKY, atol=1e-6)  # the hole is filled


def test_flux_is_kept_exactly():
    env = sun_map((0.3, 0.8, 0.5))
    split = extract_lights(env)
    h, w, _ = env.data.shape
    omega = latlong_row_solid_angles(h, w)[:, None, None]
    total = (env.data.astype(float) * omega).sum(axis=(0, 1))
    kept = (split.residual.data.astype(float) * omega).sum(axis=(0, 1))
    np.testing.assert_allclose(kept + sum(l.irradiance for l in split.lights), total, rtol=1e-6)


def test_two_suns_sorted_by_flux_and_the_last_light_holds_the_rest():
    sky = (
        S.constant(SKY) + S.cap(unit((1, 1, 0)), 2.0, 5000.0) + S.cap(unit((-1, 1, 1)), 2.0, 800.0)
    )
    env = sky.to_environment(WIDTH)
    both = extract_lights(env)
    assert len(both.lights) == 2
    assert angle_deg(both.lights[0].direction, (1, 1, 0)) < TEXEL_DEG
    assert angle_deg(both.lights[1].direction, (-1, 1, 1)) < TEXEL_DEG
    one = extract_lights(env, max_lights=1)  # one light: both suns' texels
    assert len(one.lights) == 1
    np.testing.assert_allclose(
        one.lights[0].irradiance, both.lights[0].irradiance + both.lights[1].irradiance, rtol=1e-9
    )
    np.testing.assert_allclose(one.residual.data, SKY, atol=1e-6)
    none = extract_lights(env, max_lights=0)
    assert none.lights == () and none.residual.data.max() > 4000  # every sun stays


def test_lights_turn_with_the_environment():
    env = sun_map((0.3, 0.8, 0.5))
    R = axis_rotation("y", 0.9) @ axis_rotation("x", 0.4)
    turned = extract_lights(env.rotated(R)).lights[0].direction
    assert angle_deg(turned, R @ unit((0.3, 0.8, 0.5))) < TEXEL_DEG / 2
    assert angle_deg(turned, R @ extract_lights(env).lights[0].direction) < 1e-6
    assert angle_deg(extract_lights(env).rotated(R).lights[0].direction, turned) < 1e-6


def test_a_sky_without_a_sun_has_no_lights():
    env = S.gradient().to_environment(256)
    split = extract_lights(env)
    assert split.lights == ()
    np.testing.assert_array_equal(split.residual.data, env.data)


def test_lights_plus_residual_sh_give_the_brute_force_irradiance():
    """Unshadowed irradiance: sum of the lights' max(0, n.d) terms + the residual at lmax 2
    against every texel of the full map summed (the sun alone is 97 % of it)."""
    env = sun_map((0.3, 0.8, 0.5))
    split = extract_lights(env)
    rng = np.random.default_rng(0)
    normals = rng.normal(size=(64, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    facing = normals @ unit((0.3, 0.8, 0.5)) > 0.2  # away from the terminator
    truth = irradiance_reference(env, normals[facing])
    hybrid = irradiance_from_sh(split.residual.project(2), normals[facing]) + sum(
        light.irradiance_at(normals[facing]) for light in split.lights
    )
    pure = irradiance_from_sh(env.project(2), normals[facing])
    hybrid_err = np.abs(hybrid - truth).max() / truth.mean()
    pure_err = np.abs(pure - truth).max() / truth.mean()
    assert hybrid_err < 0.005 and pure_err > 10 * hybrid_err


def test_a_source_across_the_pole_is_one_light():
    """A thin bright arc over the zenith: in the image, two column runs joined only at
    row 0 (which is one point on the sphere)."""
    from shvis.lighting import Environment

    h, w = 128, 256
    image = np.ones((h, w, 3), np.float32)
    image[:6, w // 4 - 1 : w // 4 + 1] = 4000.0
    image[:6, 3 * w // 4 - 1 : 3 * w // 4 + 1] = 4000.0
    split = extract_lights(Environment.from_array(image, "latlong"))
    assert len(split.lights) == 1
    assert angle_deg(split.lights[0].direction, (0, 1, 0)) < 5.0  # centred on the pole


def test_median_cut_keeps_the_flux_and_finds_a_lone_sun():
    from shvis.lighting.median_cut import median_cut_lights

    env = sun_map((0.3, 0.8, 0.5))
    h, w, _ = env.data.shape
    omega = latlong_row_solid_angles(h, w)[:, None, None]
    total = (env.data.astype(float) * omega).sum(axis=(0, 1))
    lights = median_cut_lights(env, 6)
    assert len(lights) == 64
    np.testing.assert_allclose(sum(l.irradiance for l in lights), total, rtol=1e-9)
    black_sun = (S.cap(unit((0.3, 0.8, 0.5)), 2.0, 5000.0)).to_environment(256)
    (only,) = median_cut_lights(black_sun, 0)
    assert angle_deg(only.direction, (0.3, 0.8, 0.5)) < 0.5
    # a constant sky of radiance 1: E(n) = pi for every normal; 256 lights get close
    flat = median_cut_lights(S.constant(1.0).to_environment(256), 8)
    normals = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1], [0, -1, 0]], float)
    e = sum(l.irradiance_at(normals) for l in flat)[:, 0]
    np.testing.assert_allclose(e, np.pi, rtol=0.03)


def test_a_broad_light_is_its_texels_not_its_centre():
    """A 36-degree plateau (a courtyard's sky): unshadowed irradiance is the sum over its
    own texels (brute force), at every normal -- the centre direction alone is far off."""
    env = (S.constant(0.0) + S.cap(unit((0.2, 1.0, 0.1)), 36.0, (3.0, 4.0, 6.0))).to_environment(
        256
    )
    (light,) = extract_lights(env).lights
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(400, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    truth = irradiance_reference(env, normals)  # every texel of the map
    got = light.irradiance_at(normals)
    assert np.abs(got - truth).max() < 1e-3 * truth.max()
    point = np.maximum(normals @ light.direction, 0)[:, None] * light.irradiance
    assert np.abs(point - truth).max() > 0.1 * truth.max()  # one direction is not the light


def test_shadow_rays_follow_the_light_s_flux_and_weigh_its_colours():
    """Two caps carrying 3:1 of the luminance flux get 3:1 of the rays; each ray's channel
    weights average to 1 over the rays (an unbiased per-channel estimate)."""
    env = (
        S.constant(0.0)
        + S.cap(unit((1, 1, 0)), 3.0, (300.0, 300.0, 300.0))
        + S.cap(unit((-1, 1, 0)), 3.0, (100.0, 100.0, 100.0))
    ).to_environment(512)
    (light,) = extract_lights(env, max_lights=1).lights
    dirs, ratios = light.shadow_rays(400)
    assert (dirs @ unit((1, 1, 0)) > 0.99).mean() == pytest.approx(0.75, abs=0.01)
    np.testing.assert_allclose(ratios.mean(axis=0), 1.0, atol=0.01)


def test_ray_count_follows_the_spread_not_the_region():
    """A sun inside a wide faint glow spreads little: few rays; a plateau as wide: many."""
    from shvis.lighting.lights import BASE_SHADOW_RAYS, shadow_ray_count

    sun_in_glow = (
        S.constant(0.01) + S.cap(unit((0, 1, 0)), 0.5, 4.0e5) + S.cap(unit((0, 1, 0)), 20.0, 0.6)
    )
    plateau = S.constant(0.01) + S.cap(unit((0, 1, 0)), 20.0, 50.0)
    sun = extract_lights(sun_in_glow.to_environment(512), max_lights=1).lights[0]
    wide = extract_lights(plateau.to_environment(512)).lights[0]
    assert np.degrees(sun.spread) < 3 < 15 < np.degrees(wide.spread)
    assert shadow_ray_count(sun) == BASE_SHADOW_RAYS < shadow_ray_count(wide)


def test_a_concentrated_sun_is_split_from_its_glow():
    """Core and glow: the disc becomes the first light, the aureole a second; a plateau
    of even brightness stays one light."""
    sky = (
        S.constant(0.1)
        + S.cap(unit((0.3, 0.9, 0.2)), 0.6, 2.0e5)
        + S.cap(unit((0.3, 0.9, 0.2)), 8.0, 40.0)
    )
    split = extract_lights(sky.to_environment(1024))
    assert len(split.lights) == 2
    core, glow = split.lights
    assert np.degrees(core.radius) < 1.0 < 6.0 < np.degrees(glow.radius)
    plateau = (S.constant(0.1) + S.cap(unit((0.3, 0.9, 0.2)), 8.0, 40.0)).to_environment(1024)
    assert len(extract_lights(plateau).lights) == 1


def test_a_delta_sun_rings_on_the_closed_form_share_of_directions():
    """Irradiance of a point sun at lmax 2: 1/4 + c/2 + (5/16) P2(c) < 0 for c in the roots
    of 15 c^2 + 16 c + 3, i.e. (c2 - c1) / 2 = 29.06 % of the sphere."""
    from shvis.lighting.ringing import ringing

    env = (S.constant(0.0) + S.cap(unit((0.3, 0.8, 0.5)), 0.5, 1.0e5)).to_environment(1024)
    c1, c2 = (-16 - np.sqrt(76)) / 30, (-16 + np.sqrt(76)) / 30
    found = ringing(env.project(2))
    assert found.fraction == pytest.approx((c2 - c1) / 2, abs=0.005)
    assert found.message().startswith("29.") and "try --lights 1 or lmax 4" in found.message()
    split = extract_lights(env)
    assert ringing(split.residual_sh(2), split.lights).message() is None  # the sun is a light
    # the lights' own irradiance counts: one facing the ringing band lifts it above zero
    from shvis.lighting.lights import DirectionalLight

    lift = DirectionalLight.disc(-unit((0.3, 0.8, 0.5)), 0.0, env.project(0)[0] * 40)
    assert ringing(env.project(2), [lift]).fraction < found.fraction / 2
