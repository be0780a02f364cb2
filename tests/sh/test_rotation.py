"""SH rotation: group identities, quadrature truth, closed forms and gimbal lock."""

import numpy as np
import pytest

from shvis.sh import (
    eval_basis,
    gauss_legendre,
    n_coeffs,
    project,
    rotate,
    rotation_blocks,
    rotation_matrix,
)
from shvis.sh.euler import (
    axis_rotation,
    rotation_blocks_euler,
    rotation_blocks_from_euler_angles,
    rotation_blocks_quadrature,
)
from shvis.sh.sampling import random_rotation

quadrature_blocks = rotation_blocks_quadrature  # the truth: exact quadrature


def max_block_diff(a, b):
    return max(np.abs(x - y).max() for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_blocks_orthogonal_with_det_one(seed):
    for l, M in enumerate(rotation_blocks(random_rotation(seed), 20)):
        np.testing.assert_allclose(M @ M.T, np.eye(2 * l + 1), atol=1e-12)
        assert np.linalg.det(M) == pytest.approx(1.0, abs=1e-10)


def test_homomorphism_to_l20():
    A, B = random_rotation(3), random_rotation(4)
    ab = rotation_blocks(A @ B, 20)
    prod = [x @ y for x, y in zip(rotation_blocks(A, 20), rotation_blocks(B, 20), strict=True)]
    assert max_block_diff(ab, prod) < 1e-12


def test_rotate_projection_equals_projection_of_rotated_function():
    lmax = 10
    R = random_rotation(5)
    c = np.random.default_rng(0).normal(size=(n_coeffs(lmax), 3))
    f = lambda d: eval_basis(d, lmax) @ c  # noqa: E731
    dirs, w = gauss_legendre(lmax)
    rotated_function = project(f(dirs @ R), dirs, w, lmax)  # rows of dirs @ R are R^T d
    np.testing.assert_allclose(rotate(c, R), rotated_function, atol=1e-12)


def test_matches_quadrature_truth():
    R = random_rotation(6)
    assert max_block_diff(rotation_blocks(R, 12), quadrature_blocks(R, 12)) < 1e-12


def test_z_rotation_closed_form():
    """Y_11 ~ -x turned by alpha about +Z is cos(a) Y_11 + sin(a) Y_1-1 (by hand)."""
    a = 0.7
    c = np.zeros(4)
    c[3] = 1.0
    np.testing.assert_allclose(
        rotate(c, axis_rotation("z", a)), [0, np.sin(a), 0, np.cos(a)], atol=1e-15
    )
    for l, M in enumerate(rotation_blocks(axis_rotation("z", a), 6)):
        for m in range(1, l + 1):
            np.testing.assert_allclose(M[l + m, l + m], np.cos(m * a), atol=1e-13)
            np.testing.assert_allclose(M[l - m, l + m], np.sin(m * a), atol=1e-13)


def test_band_one_rotates_a_linear_function():
    """f(w) = a.w has band-1 coefficients ~ (-a_y, a_z, -a_x); turning f turns a."""
    a = np.array([0.3, -1.2, 0.5])
    k = np.sqrt(4 * np.pi / 3)
    c = np.zeros(4)
    c[1:] = np.array([-a[1], a[2], -a[0]]) / k
    R = random_rotation(8)
    b = R @ a
    np.testing.assert_allclose(rotate(c, R)[1:], np.array([-b[1], b[2], -b[0]]) / k, atol=1e-14)


def test_agrees_with_euler_reference_away_from_gimbal_lock():
    for seed in range(5):
        R = random_rotation(seed)
        assert (
            max_block_diff(rotation_blocks(R, 10), rotation_blocks_from_euler_angles(R, 10)) < 1e-11
        )


@pytest.mark.parametrize("beta", [0.0, np.pi])
def test_euler_angles_fail_at_gimbal_lock_and_the_recursion_does_not(beta):
    """At beta = 0 / pi only alpha +- gamma is defined; noise of 1e-13 then decides the split."""
    alpha, gamma = 0.9, -0.4
    exact = axis_rotation("z", alpha) @ axis_rotation("y", beta) @ axis_rotation("z", gamma)
    noise = np.random.default_rng(1).normal(scale=1e-13, size=(3, 3))
    u, _, vt = np.linalg.svd(exact + noise)
    R = u @ vt  # a valid rotation within 1e-13 of the exact one
    truth = quadrature_blocks(R, 8)
    assert max_block_diff(rotation_blocks(R, 8), truth) < 1e-11
    assert max_block_diff(rotation_blocks_from_euler_angles(R, 8), truth) > 1e-3
    # the zxzxz product itself is exact: with the true angles it matches
    assert (
        max_block_diff(rotation_blocks_euler(alpha, beta, gamma, 8), quadrature_blocks(exact, 8))
        < 1e-11
    )


def test_rotation_matrix_equals_the_projection_of_the_rotated_basis():
    """Oracle: D_ij = int Y_i(w) Y_j(R^T w) dw by exact quadrature, every entry (so the
    zero blocks between bands are measured, not assumed)."""
    from shvis.sh import eval_basis, gauss_legendre

    lmax = 5
    R = random_rotation(2)
    dense = rotation_matrix(R, lmax)
    dirs, w = gauss_legendre(2 * lmax + 1)
    quad = (eval_basis(dirs, lmax) * w[:, None]).T @ eval_basis(dirs @ R, lmax)
    np.testing.assert_allclose(dense, quad, atol=1e-12)


@pytest.mark.parametrize(
    "R, match",
    [
        (np.diag([1.0, 1.0, -1.0]), "det"),
        (np.eye(3) * 2, "orthonormal"),
        (np.eye(2), "3x3"),
        (np.full((3, 3), np.nan), "NaN"),
    ],
)
def test_bad_rotations(R, match):
    with pytest.raises(ValueError, match=match):
        rotation_blocks(R, 2)


def test_bad_coefficient_lengths():
    with pytest.raises(ValueError, match=r"\(lmax \+ 1\)\^2"):
        rotate(np.ones(7), np.eye(3))
    with pytest.raises(ValueError, match="blocks cover"):
        rotate(np.ones(16), np.eye(3), blocks=rotation_blocks(np.eye(3), 2))
