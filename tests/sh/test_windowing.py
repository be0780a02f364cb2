"""Windowing: identities of the windows and deringing a narrow cap."""

import numpy as np
import pytest

from shvis.sh import apply_window, dering, project_function, window
from shvis.sh.windowing import WINDOW_KINDS, reconstruction_minimum


def narrow_cap(lmax, half_angle_deg=10.0):
    """A bright cap of 10 degrees about +Z, projected with a dense exact-enough rule."""
    f = lambda d: (d[:, 2] > np.cos(np.radians(half_angle_deg))).astype(float) * 50.0  # noqa: E731
    return project_function(f, lmax, method="gauss_legendre", n=2 * 400**2)


@pytest.mark.parametrize("kind", WINDOW_KINDS)
def test_window_identities(kind):
    np.testing.assert_allclose(window(10, kind, 0.0), 1.0)
    w = window(10, kind, 1.0)
    assert w[0] == 1.0
    assert np.all(np.diff(w) <= 1e-15)


def test_cutoff_windows_vanish_beyond_cutoff():
    w = window(10, "hanning", 2.0)  # cutoff band W = 11 / 2 = 5.5
    assert np.all(w[6:] == 0) and np.all(w[:6] > 0)


def test_narrow_cap_rings_and_dering_removes_it():
    c = narrow_cap(10)
    assert reconstruction_minimum(c) < -0.5  # Gibbs ringing: negative radiance
    for kind in ("hanning", "lanczos", "gaussian"):
        res = dering(c, kind=kind)
        assert res.min_before < -0.5
        assert res.min_after >= -1e-6
        weaker = apply_window(c, window(10, kind, 0.9 * res.strength))
        assert reconstruction_minimum(weaker) < 0  # the weakest window that works


def test_non_negative_input_unchanged():
    c = np.zeros(9)
    c[0] = 1.0
    res = dering(c)
    assert res.strength == 0.0 and np.array_equal(res.coeffs, c)


def test_bad_window():
    with pytest.raises(ValueError, match="unknown window kind"):
        window(4, "blackman")
    with pytest.raises(ValueError, match="strength"):
        window(4, "hanning", -1.0)
