"""The README's picture of the workbench, made here at 1280 x 720 with the defaults.

The demo scene under the built-in sun sky (written as an EXR and opened from the File
menu's path), so the window picks the hybrid by itself: the sun as a shadowed light plus
the residual SH. The picture is checked where it is made; with
``SHVIS_WRITE_README_PICTURE=1`` it also replaces ``docs/images/workbench.png`` (the
README's *Using the workbench*), so that a plain test run leaves the checkout as it was.
"""

import os
import shutil
from pathlib import Path

import numpy as np
from PIL import Image

from shvis.app.main import DEMO_BAKE
from shvis.app.model import MeshEntry
from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.lighting.report import load_environment
from shvis.lighting.tonemap import REC709
from shvis.mesh.generate import demo_scene

PICTURE = Path(__file__).resolve().parents[2] / "docs" / "images" / "workbench.png"
SIZE = (1280, 720)
MAX_BYTES = 500_000
#: The demo's turn of the sky (shvis.app.main): the shadow falls towards the camera.
DEMO_YAW = 160.0


def test_the_readme_screenshot_shows_the_hybrid_and_its_shadow(window, qtbot, tmp_path):
    model = window.model
    scene = {k: v for k, v in DEMO_BAKE.items() if k != "lmax"}
    baked = bake(demo_scene(), DEMO_BAKE["lmax"], **scene)
    model.remove_mesh(0)
    model.add_mesh(MeshEntry("demo", baked))
    model.set_display(lmax=DEMO_BAKE["lmax"])
    model.auto_lights = model.auto_exposure = True  # as `shvis demo` opens (the fixture resets)
    sky = tmp_path / "sky.exr"
    load_environment("sky").save(sky)
    assert window.open_environment(str(sky))
    model.set_env_angles(DEMO_YAW, 0.0, 0.0)
    assert model.max_lights >= 1 and "sun found" in window.log.messages[-1]
    window.resize(*SIZE)
    try:
        qtbot.waitUntil(lambda: (window.width(), window.height()) == SIZE, timeout=5000)
        window.reset_camera()
        window.update_status()  # the status bar of this scene, not the timer's last
        window.save_screenshot(tmp_path / PICTURE.name)
    finally:
        window.resize(1200, 800)
    made = tmp_path / PICTURE.name
    assert made.stat().st_size < MAX_BYTES
    picture = np.asarray(Image.open(made).convert("RGB"), float)
    assert picture.shape[:2] == SIZE[::-1]
    view = window.plotter.interactor
    corner = view.mapTo(window, view.rect().topLeft())
    x, y = corner.x(), corner.y()
    region = picture[y : y + view.height(), x : x + view.width()] @ REC709
    assert region.size > 0.1 * picture[..., 0].size and region.std() > 10  # not blank
    # the shadow: ground the sun does not reach is far darker than the lit ground
    irradiance = window.view.meshes[0].model_irradiance() @ REC709
    ground = BakedMesh.from_polydata(baked).part_ids == 1
    lit = np.percentile(irradiance[ground], 90)
    assert np.mean(irradiance[ground] < 0.5 * lit) > 0.01
    if os.environ.get("SHVIS_WRITE_README_PICTURE") == "1":
        shutil.copyfile(made, PICTURE)
    committed = Image.open(PICTURE)
    assert committed.size == SIZE and PICTURE.stat().st_size < MAX_BYTES
