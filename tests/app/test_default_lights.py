"""A map opened in the workbench gets the hybrid when a sun dominates it, pure SH otherwise.

Real files (EXR written here), real Qt, real VTK and Embree; the oracle is the ray-traced
reference that uses no SH (``shvis.accuracy.reference_irradiance``).
"""

import numpy as np
import pytest

from shvis.accuracy.reference import reference_irradiance
from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.lighting import synthetic as S
from shvis.lighting.tonemap import REC709
from shvis.mesh.generate import demo_scene

#: The ground part of the demo scene.
GROUND = 1
#: Ground vertices the reference finds below this share of the lit ground: the cast shadow.
IN_SHADOW = 0.5


@pytest.fixture(scope="module")
def small_demo():
    """The demo scene (a blob on a ground plane), small: its shadow on the ground."""
    return bake(demo_scene(3000), 4, "shadowed", 64)


@pytest.fixture
def auto_window(window, small_demo):
    """The test window on the small demo, choosing its lights as the workbench does."""
    window.model.remove_mesh(0)
    window.model.add_mesh(MeshEntry("demo", small_demo))
    window.model.auto_lights = True
    yield window
    window.model.auto_lights = False
    window.model.max_lights = 0


def _open(window, tmp_path, name, sky):
    path = tmp_path / f"{name}.exr"
    sky.to_environment(256).save(path)
    assert window.open_environment(str(path))
    return window.model.environment


def test_a_sunny_map_opens_as_the_hybrid_and_its_shadow_side_is_darker(auto_window, tmp_path):
    window, model = auto_window, auto_window.model
    env = _open(window, tmp_path, "sunny", S.sun_sky())
    assert model.max_lights >= 1 and model.auto_lights
    assert window.view.meshes[0].lights
    assert "sun found" in window.log.messages[-1] and "Lights: none" in window.log.messages[-1]
    assert "sun found" in window.statusBar().currentMessage()
    hybrid = window.view.meshes[0].model_irradiance() @ REC709
    mesh = model.meshes[0].baked
    ground = np.flatnonzero(BakedMesh.from_polydata(mesh).part_ids == GROUND)
    reference = reference_irradiance(mesh, env, rays=256, vertices=ground).irradiance @ REC709
    shadow = reference < IN_SHADOW * np.percentile(reference, 90)
    assert 20 < shadow.sum() < 0.5 * len(ground)  # a cast shadow, not the whole ground
    shadowed, truth = ground[shadow], reference[shadow]
    # the user's choice wins: the lights box to none shows pure SH, and undo brings it back
    window.display_controls.lights_box.setValue(0)
    assert model.max_lights == 0 and not model.auto_lights
    pure = window.view.meshes[0].model_irradiance() @ REC709
    assert hybrid[shadowed].mean() < 0.8 * pure[shadowed].mean()  # pure SH lights the shadow
    hybrid_error = np.abs(hybrid[shadowed] - truth).mean()
    pure_error = np.abs(pure[shadowed] - truth).mean()
    assert hybrid_error < 0.5 * pure_error, (hybrid_error, pure_error)
    # the next map keeps the user's choice
    _open(window, tmp_path, "sunny-again", S.sun_sky(sun_direction=(-0.3, 0.8, 0.5)))
    assert model.max_lights == 0
    assert window.undo()  # the lights box step
    assert model.max_lights >= 1 and model.auto_lights
    assert window.display_controls.lights_box.value() == model.max_lights
    assert window.redo()
    assert model.max_lights == 0 and not model.auto_lights


def test_an_overcast_map_opens_as_pure_sh(auto_window, tmp_path):
    window, model = auto_window, auto_window.model
    model.max_lights = 3  # whatever the map before had
    _open(window, tmp_path, "overcast", S.gradient())
    assert model.max_lights == 0 and window.view.meshes[0].lights == ()
    assert "pure SH" in window.log.messages[-1]
    # a sun behind clouds: found, but far from dominant
    dim = S.gradient() + S.cap((0.45, 0.6, 0.66), 2.5, (20.0, 20.0, 20.0))
    _open(window, tmp_path, "hazy", dim)
    assert model.max_lights == 0
    assert "no dominant light" in window.log.messages[-1]
