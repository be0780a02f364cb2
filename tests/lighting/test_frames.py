"""Frame conventions of lat-long and cube maps, pinned to docs/conventions.md."""

import numpy as np
import pytest

from shvis.lighting import Environment
from shvis.lighting import synthetic as S
from shvis.lighting.frames import (
    FACE_AXES,
    UP_Z_ROTATION,
    cube_directions,
    cube_face_coords,
    cube_face_size_for,
    cube_texel_solid_angles,
    latlong_directions,
    latlong_pixel_coords,
    latlong_row_solid_angles,
)
from shvis.sh import rotate
from shvis.sh.euler import axis_rotation


def test_latlong_landmarks():
    """Left edge -Z, quarter +X, centre +Z, three quarters -X, top row +Y."""
    h, w = 64, 128
    d = latlong_directions(h, w)
    mid = h // 2  # the row just below the horizon
    np.testing.assert_allclose(d[mid, 0], [0, 0, -1], atol=0.05)
    np.testing.assert_allclose(d[mid, w // 4], [1, 0, 0], atol=0.05)
    np.testing.assert_allclose(d[mid, w // 2], [0, 0, 1], atol=0.05)
    np.testing.assert_allclose(d[mid, 3 * w // 4], [-1, 0, 0], atol=0.05)
    assert d[0, :, 1].min() > 0.99


def test_latlong_inverse():
    h, w = 32, 64
    d = latlong_directions(h, w).reshape(-1, 3)
    row, col = latlong_pixel_coords(d, h, w)
    rr, cc = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    np.testing.assert_allclose(row, rr.ravel(), atol=1e-9)
    np.testing.assert_allclose(col, cc.ravel(), atol=1e-9)


def test_solid_angles_sum_to_the_sphere():
    assert latlong_row_solid_angles(100, 200).sum() * 200 == pytest.approx(4 * np.pi)
    assert cube_texel_solid_angles(33).sum() * 6 == pytest.approx(4 * np.pi)


def test_cube_solid_angle_against_monte_carlo():
    """Texel solid angle by the exact formula vs the fraction of random rays hitting it."""
    rng = np.random.default_rng(0)
    d = rng.normal(size=(400_000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    face, a, b = cube_face_coords(d)
    size = 4
    hit = (face == 0) & (a > 0.5) & (b > 0.5)  # the top-right texel of +X
    p = hit.mean()
    stderr = np.sqrt(p * (1 - p) / len(d)) * 4 * np.pi
    assert abs(4 * np.pi * p - cube_texel_solid_angles(size)[0, 3]) < 4 * stderr


def test_cube_faces_are_right_handed_and_unmirrored():
    for fwd, up, right in FACE_AXES:
        np.testing.assert_allclose(np.cross(fwd, up), right)
    d = cube_directions(8)
    # +X face: its right edge leans to +Z, its top to +Y; centre column looks along +X
    assert d[0, 4, 7, 2] > 0.5 and d[0, 0, 4, 1] > 0.5
    face, a, b = cube_face_coords(d.reshape(-1, 3))
    np.testing.assert_array_equal(face, np.repeat(np.arange(6), 64))


def test_thesis_cube_size():
    assert cube_face_size_for(2048) == 512
    assert cube_face_size_for(3000) == 512  # floor(750) rounded down to a power of two


@pytest.mark.parametrize(
    "axis, pixel",
    [
        ((1, 0, 0), (0.5, 0.25)),
        ((0, 0, 1), (0.5, 0.5)),
        ((0, 0, -1), (0.5, 0.0)),
        ((0, 1, 0), (0.0, None)),
    ],
)
def test_sun_lands_where_the_design_says(axis, pixel):
    env = (S.constant(0.01) + S.cap(axis, 3.0, 100.0)).to_environment(256)
    lum = env.data.sum(axis=2)
    i, j = np.unravel_index(np.argmax(lum), lum.shape)
    h, w = lum.shape
    assert abs(i / h - pixel[0]) < 0.03
    if pixel[1] is not None:
        frac = (j + 0.5) / w
        assert min(abs(frac - pixel[1]), 1 - abs(frac - pixel[1])) < 0.03


def test_up_z_is_the_documented_rotation():
    np.testing.assert_allclose(UP_Z_ROTATION, axis_rotation("x", np.pi / 2), atol=1e-15)
    img = S.lobe((0.2, 0.9, 0.3), 2).to_environment(128).data
    z_up = Environment.from_array(img, up="z")
    turned = Environment.from_array(img).rotated(UP_Z_ROTATION)
    np.testing.assert_allclose(z_up.project(4), turned.project(4), atol=1e-12)
    # the image's top row (+Y in the file) is world +Z
    assert z_up.radiance(np.array([[0.2, -0.3, 0.9]]))[0, 0] == pytest.approx(
        Environment.from_array(img).radiance(np.array([[0.2, 0.9, 0.3]]))[0, 0], rel=1e-6
    )


def test_rotated_moves_coefficients_as_sh_rotate_does():
    env = (S.gradient() + S.cap((0.3, 0.5, 0.8), 15, 5.0)).to_environment(256)
    R = axis_rotation("y", 0.7) @ axis_rotation("x", -0.3)
    np.testing.assert_allclose(env.rotated(R).project(6), rotate(env.project(6), R), atol=1e-12)
    # and the radiance really moved: L'(R d) = L(d)
    d = np.array([[0.3, 0.5, 0.8]]) / np.linalg.norm([0.3, 0.5, 0.8])
    assert env.rotated(R).radiance(d @ R.T)[0, 0] == pytest.approx(env.radiance(d)[0, 0], rel=1e-6)
