"""The real SH basis against scipy, sphericart, closed forms, quadrature and identities."""

import numpy as np
import pytest
import scipy.special
import sphericart

from shvis.sh import eval_basis, index, n_coeffs
from shvis.sh.basis import SPHERICART_MAX_LMAX, eval_basis_factorial
from shvis.sh.conventions import MAX_LMAX, band_and_order
from shvis.sh.sampling import gauss_legendre

#: float64 evaluation of a three-term recurrence: a few ulp per band.
TIGHT = 1e-12


def random_dirs(n, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1)[:, None]


def scipy_real_basis(dirs, lmax):
    """Real SH from scipy's complex Y_l^m (Condon-Shortley phase included)."""
    theta = np.arccos(np.clip(dirs[:, 2], -1, 1))
    phi = np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi)
    out = np.empty((len(dirs), n_coeffs(lmax)))
    for l in range(lmax + 1):
        for m in range(0, l + 1):
            y = scipy.special.sph_harm_y(l, m, theta, phi)
            if m == 0:
                out[:, index(l, 0)] = y.real
            else:
                out[:, index(l, m)] = np.sqrt(2) * y.real
                out[:, index(l, -m)] = np.sqrt(2) * y.imag
    return out


@pytest.mark.parametrize("engine", ["recurrence", "auto"])
def test_matches_scipy_to_l40(engine):
    dirs = random_dirs(300)
    dirs[:2] = [[0, 0, 1], [0, 0, -1]]
    ours = eval_basis(dirs, 40, engine=engine)
    np.testing.assert_allclose(ours, scipy_real_basis(dirs, 40), atol=TIGHT, rtol=0)


def test_closed_forms_up_to_l2():
    x, y, z = random_dirs(50).T
    Y = eval_basis(np.stack([x, y, z], 1), 2)
    k1 = np.sqrt(3 / (4 * np.pi))
    expected = np.stack(
        [
            np.full_like(x, np.sqrt(1 / (4 * np.pi))),
            -k1 * y,
            k1 * z,
            -k1 * x,
            np.sqrt(15 / (4 * np.pi)) * x * y,
            -np.sqrt(15 / (4 * np.pi)) * y * z,
            np.sqrt(5 / (16 * np.pi)) * (3 * z**2 - 1),
            -np.sqrt(15 / (4 * np.pi)) * x * z,
            np.sqrt(15 / (16 * np.pi)) * (x**2 - y**2),
        ],
        axis=1,
    )
    np.testing.assert_allclose(Y, expected, atol=TIGHT)


def test_sphericart_through_the_sign_adapter():
    """sphericart omits the Condon-Shortley phase: theirs = (-1)^|m| ours."""
    dirs = random_dirs(200)
    theirs = sphericart.SphericalHarmonics(12).compute(dirs)
    _, m = band_and_order(n_coeffs(12))
    np.testing.assert_allclose(
        eval_basis(dirs, 12, engine="recurrence") * (-1.0) ** np.abs(m), theirs, atol=TIGHT
    )


def test_orthonormal_under_exact_quadrature_l30():
    dirs, w = gauss_legendre(30)
    Y = eval_basis(dirs, 30)
    np.testing.assert_allclose(Y.T @ (w[:, None] * Y), np.eye(n_coeffs(30)), atol=1e-10)


def test_orthonormal_under_exact_quadrature_l100_selected_orders():
    """The Legendre part at l=100 (orthogonality across m is the phi sum's job)."""
    dirs, w = gauss_legendre(100)
    Y = eval_basis(dirs, 100, engine="recurrence")
    band, m = band_and_order(Y.shape[1])
    cols = np.flatnonzero(np.isin(m, [0, 1, -1, 37, -73, 100]))
    gram = Y[:, cols].T @ (w[:, None] * Y[:, cols])
    np.testing.assert_allclose(gram, np.eye(len(cols)), atol=1e-10)


def test_poles_and_addition_theorem_at_l500():
    lmax = 500
    dirs = np.vstack([[[0, 0, 1], [0, 0, -1]], random_dirs(20, seed=3)])
    Y = eval_basis(dirs, lmax)
    assert np.all(np.isfinite(Y))
    band, m = band_and_order(Y.shape[1])
    for row, sign in ((0, 1.0), (1, -1.0)):  # at the poles only m = 0 survives
        zonal = m == 0
        np.testing.assert_allclose(
            Y[row, zonal],
            np.sqrt((2 * band[zonal] + 1) / (4 * np.pi)) * sign ** band[zonal],
            rtol=1e-10,
        )
        assert np.abs(Y[row, ~zonal]).max() < 1e-12
    # Unsoeld's addition theorem: sum_m Y_lm(w)^2 = (2l + 1) / (4 pi) for every w and l.
    sums = np.zeros((len(dirs), lmax + 1))
    np.add.at(sums.T, band, (Y**2).T)
    np.testing.assert_allclose(
        sums, np.broadcast_to((2 * np.arange(lmax + 1) + 1) / (4 * np.pi), sums.shape), rtol=1e-9
    )


def test_thesis_factorial_form_breaks_near_l85_and_recurrence_does_not():
    dirs = random_dirs(50, seed=7)
    ref = eval_basis(dirs, 95, engine="recurrence")
    fact = eval_basis_factorial(dirs, 95)
    band, _ = band_and_order(ref.shape[1])
    good = band <= 80
    np.testing.assert_allclose(fact[:, good], ref[:, good], atol=1e-9)
    broken = band >= 86
    err = np.abs(fact[:, broken] - ref[:, broken])
    assert (~np.isfinite(fact[:, broken])).any() or np.nanmax(err) > 1e-3


def test_float32_error_grows_with_l():
    dirs = random_dirs(400, seed=2)
    err = []
    for lmax in (4, 40):
        ref = eval_basis(dirs, lmax, engine="recurrence")
        f32 = eval_basis(dirs, lmax, dtype=np.float32, engine="recurrence")
        err.append(np.abs(f32 - ref).max())
    assert err[0] < 1e-5  # float32 epsilon 6e-8 times a handful of steps
    assert err[1] > 3 * err[0]


def test_sphericart_limit_is_respected():
    """sphericart 2.0.4 is wrong by O(1) from l ~ 90; auto must not use it there."""
    dirs = random_dirs(100, seed=4)
    ref = eval_basis(dirs, 95, engine="recurrence")
    raw = eval_basis(dirs, 95, engine="sphericart")
    assert np.abs(raw - ref).max() > 1e-3
    np.testing.assert_allclose(eval_basis(dirs, 95), ref, atol=0)
    assert SPHERICART_MAX_LMAX < 86
    lim = SPHERICART_MAX_LMAX
    np.testing.assert_allclose(
        eval_basis(dirs, lim, engine="sphericart"),
        eval_basis(dirs, lim, engine="recurrence"),
        atol=1e-11,
    )


def test_input_is_normalised():
    d = random_dirs(10)
    np.testing.assert_allclose(eval_basis(3.5 * d, 4), eval_basis(d, 4), atol=1e-14)


@pytest.mark.parametrize(
    "bad, match",
    [
        ([[0.0, 0.0, 0.0]], "non-zero"),
        ([[np.nan, 0.0, 1.0]], "finite"),
        ([[np.inf, 0.0, 1.0]], "finite"),
        (np.zeros((4, 2)), r"shape \(n, 3\)"),
    ],
)
def test_bad_directions(bad, match):
    with pytest.raises(ValueError, match=match):
        eval_basis(np.asarray(bad), 2)


@pytest.mark.parametrize("lmax", [-1, MAX_LMAX + 1, 2.5, True])
def test_bad_lmax(lmax):
    with pytest.raises(ValueError, match="lmax"):
        eval_basis(random_dirs(3), lmax)


def test_unknown_engine():
    with pytest.raises(ValueError, match="engine"):
        eval_basis(random_dirs(3), 2, engine="fast")
