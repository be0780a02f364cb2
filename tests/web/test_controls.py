"""The page's controls write through the model and read back what it holds (no browser)."""

import numpy as np
import pytest

from shvis.app.model import MAX_LIGHTS, MeshEntry, SceneModel
from shvis.bake.cache import load_baked
from shvis.lighting.report import load_environment
from shvis.sh.euler import euler_yaw_pitch_roll
from shvis.web import controls


@pytest.fixture
def model(baked_vtp):
    model = SceneModel()
    model.set_environment(load_environment("sky"))
    model.add_mesh(MeshEntry("blob", load_baked(baked_vtp)))
    return model


def test_each_control_sets_its_model_field(model):
    for key, value in [("lmax", 1), ("mode", "sh"), ("exposure", -1.5), ("operator", "filmic")]:
        controls.apply(model, key, value)
        assert controls.values(model)[key] == value
    assert (model.lmax, model.display.mode, model.display.exposure) == (1, "sh", -1.5)
    assert model.display.operator == "filmic"
    controls.apply(model, "yaw", 30)
    controls.apply(model, "pitch", -20)
    # the light's rotation is Ry(30) Rx(-20), built independently of the angles' order
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    c, s = np.cos(np.radians(-20)), np.sin(np.radians(-20))
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    np.testing.assert_allclose(model.env_rotation(), ry @ rx, atol=1e-12)
    np.testing.assert_allclose(euler_yaw_pitch_roll(30, -20, 0), ry @ rx, atol=1e-12)
    controls.apply(model, "lights", 2)
    assert model.max_lights == 2 and len(model.lights()) >= 1


def test_bad_values_are_the_models_errors_and_lmax_is_clamped(model):
    controls.apply(model, "lmax", model.max_lmax + 3)  # clamped, as the window's spin box
    assert controls.values(model)["lmax"] == model.max_lmax == 2
    with pytest.raises(ValueError, match="lights must be in"):
        controls.apply(model, "lights", MAX_LIGHTS + 1)
    with pytest.raises(ValueError, match="no control"):
        controls.apply(model, "roll", 1)
    with pytest.raises(ValueError, match="unknown tonemap operator"):
        controls.apply(model, "operator", "drago")


def test_modes_offered_fit_the_bake(model):
    modes = controls.display_modes(model)
    assert "error" not in modes and "sh_ao" in modes
    assert [m for m in modes if m.startswith("band:")] == [
        f"band:{l}" for l in range(model.max_lmax + 1)
    ]


@pytest.mark.render
def test_serve_refuses_bad_input_before_serving(tmp_path, baked_vtp, capsys):
    from shvis.cli import main

    missing = tmp_path / "missing.ply"
    assert main(["serve", str(missing), "--port", "0"]) == 2
    assert f"{missing}: no such file" in capsys.readouterr().err
    assert main(["serve", str(baked_vtp), "--lmax", "5", "--port", "0"]) == 2
    assert "the bake holds lmax 2, not 5" in capsys.readouterr().err
