"""Tonemapping curves against their published formulas and a response-curve file."""

import numpy as np
import pytest

from shvis.lighting.tonemap import (
    OPERATORS,
    CameraResponse,
    apply_operator,
    srgb_encode,
    to_uint8,
    tonemap,
)


def test_srgb_reference_values():
    """IEC 61966-2-1: 0.5 linear is 0.7354 encoded; 0.0031308 is the linear/power joint."""
    assert srgb_encode(0.5) == pytest.approx(0.735356, abs=1e-6)
    a = srgb_encode(0.0031308 - 1e-9)
    b = srgb_encode(0.0031308 + 1e-9)
    assert abs(a - b) < 1e-6


def test_operators():
    x = np.array([0.0, 0.5, 1.0, 4.0])
    np.testing.assert_allclose(apply_operator(x, "reinhard"), x / (1 + x))
    np.testing.assert_allclose(apply_operator(x, "linear"), [0, 0.5, 1, 1])
    f = apply_operator(np.linspace(0, 20, 200), "filmic")
    assert np.all(np.diff(f) >= 0) and f[0] == 0 and f[-1] <= 1


@pytest.mark.parametrize("operator", OPERATORS)
def test_exposure_is_a_power_of_two_scale(operator):
    x = np.full((1, 3), 0.25)
    assert tonemap(x, exposure=1.0, operator=operator, gamma=1.0) == pytest.approx(
        tonemap(2 * x, operator=operator, gamma=1.0)
    )


def test_gamma_and_quantisation():
    assert tonemap(np.array([0.25]), operator="linear", gamma=2.0)[0] == pytest.approx(0.5)
    np.testing.assert_array_equal(to_uint8(np.array([0.0, 0.5, 1.0, 2.0])), [0, 128, 255, 255])


def test_response_curve_file_inverts_a_gamma_camera(tmp_path):
    """A camera with z = 255 x^(1/2.2) has g(z) = 2.2 ln(z / 255); the LUT must undo it."""
    z = np.arange(256)
    g = 2.2 * np.log(np.maximum(z, 0.5) / 255.0)
    lines = ["% HDR Shop camera response, ln exposure per pixel value", "["]
    lines += [f"{v:.8f} {v:.8f} {v:.8f};" for v in g] + ["];"]
    (tmp_path / "cam.m").write_text("\n".join(lines))
    curve = CameraResponse.load(tmp_path / "cam.m")
    x = np.array([[0.05, 0.2, 0.8]])
    np.testing.assert_allclose(curve.apply(x), x ** (1 / 2.2), atol=2e-3)
    np.testing.assert_allclose(tonemap(x, response=curve), x ** (1 / 2.2), atol=2e-3)
    assert curve.lut(64).shape == (64, 3)


def test_bad_response_files(tmp_path):
    (tmp_path / "bad.m").write_text("1 2\n3 4\n")
    with pytest.raises(ValueError, match=r"bad\.m: expected rows of 1 or 3"):
        CameraResponse.load(tmp_path / "bad.m")
    (tmp_path / "down.m").write_text("3\n2\n1\n")
    with pytest.raises(ValueError, match="non-decreasing"):
        CameraResponse.load(tmp_path / "down.m")
    with pytest.raises(FileNotFoundError, match="no such file"):
        CameraResponse.load(tmp_path / "none.m")
    with pytest.raises(ValueError, match="unknown tonemap operator"):
        apply_operator(np.ones(3), "aces2")
