"""Session files: a scene saved and opened into a fresh model, field by field; bad files."""

import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from shvis.app.model import MeshEntry, SceneModel
from shvis.app.session import load_session, save_session
from shvis.bake import bake_cached
from shvis.bake.baked import BakedMesh, mesh_hash
from shvis.bake.cache import cache_dir, cache_path
from shvis.bake.settings import BakeSettings
from shvis.lighting import Environment
from shvis.lighting import synthetic as S
from shvis.lighting.local import RectLight, SphereLight
from shvis.mesh import generate as G
from shvis.mesh import load_mesh
from shvis.shading.display import DisplayState

SETTINGS = BakeSettings(lmax=3, mode="shadowed", rays=16)
CAMERA = {
    "position": [3.0, 2.0, 5.0],
    "focal_point": [0.0, 0.1, 0.0],
    "view_up": [0.0, 1.0, 0.0],
    "view_angle": 30.0,
}


#: Every display field the scene changes from its default, and what a loaded session holds.
CHANGED_DISPLAY = dict(
    mode="band:2",
    exposure=1.5,
    operator="filmic",
    gamma=2.2,
    sh_scale=1.25,
    ao_exponent=0.5,
    albedo=(0.5, 0.6, 0.7),
    bent_normals=True,
)


@pytest.fixture
def scene(tmp_path, monkeypatch):
    """A model with a blob baked from a .ply, an EXR environment, lamps and changed state."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    G.blob(1500, seed=3).save(tmp_path / "blob.ply")
    S.gradient().to_environment(64).save(tmp_path / "env.exr")
    options = {"orient": "auto", "up": "y"}
    mesh = load_mesh(tmp_path / "blob.ply", warn=False, **options)
    path = cache_path("blob", mesh_hash(mesh), SETTINGS)
    baked, _ = bake_cached(mesh, path, **dataclasses.asdict(SETTINGS))
    model = SceneModel(display=DisplayState(lmax=3))
    model.set_environment(Environment.load(tmp_path / "env.exr"))
    turn = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    entry = MeshEntry("blob", baked, str(tmp_path / "blob.ply"), load_options=options)
    model.add_mesh(entry)
    model.set_mesh_placement(0, turn, [0.5, -0.25, 2.0])
    model.set_visible(0, False)
    model.set_display(**CHANGED_DISPLAY)
    model.set_env_angles(30.0, -10.0, 5.0)
    model.set_max_lights(2)
    model.set_lamps(
        [
            SphereLight([1.0, 2.0, 3.0], 0.2, [40.0, 30.0, 20.0]),
            RectLight([0.0, 3.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.25], [5.0, 5.0, 5.0]),
        ],
        strength=2.0,
    )
    return model


def test_a_session_round_trip_restores_every_field(scene, tmp_path):
    out = tmp_path / "scene.shvis.json"
    assert save_session(out, scene, CAMERA) == []
    assert json.loads(out.read_text())["version"] == 1
    bakes = sorted(cache_dir().iterdir())
    stamps = [p.stat().st_mtime_ns for p in bakes]
    fresh = SceneModel()
    assert load_session(out, fresh) == CAMERA
    assert sorted(cache_dir().iterdir()) == bakes  # the cached bake was found, not redone
    assert [p.stat().st_mtime_ns for p in bakes] == stamps
    assert fresh.display == DisplayState(lmax=3, **CHANGED_DISPLAY)
    assert fresh.auto_exposure is False  # the saved exposure is kept, not metered again
    assert fresh.env_angles == (30.0, -10.0, 5.0)
    assert fresh.max_lights == 2 and fresh.lamp_strength == 2.0
    assert fresh.environment.source == str(tmp_path / "env.exr")
    np.testing.assert_array_equal(fresh.environment.data, scene.environment.data)
    sphere, rect = fresh.lamps
    assert isinstance(sphere, SphereLight) and isinstance(rect, RectLight)
    np.testing.assert_array_equal(sphere.position, [1.0, 2.0, 3.0])
    assert sphere.radius == 0.2
    np.testing.assert_array_equal(sphere.radiance, [40.0, 30.0, 20.0])
    np.testing.assert_array_equal(rect.u, [0.5, 0.0, 0.0])
    np.testing.assert_array_equal(rect.v, [0.0, 0.0, 0.25])
    (mesh,) = fresh.meshes
    old = scene.meshes[0]
    assert (mesh.name, mesh.visible, mesh.pose) == ("blob", False, 0.0)
    assert mesh.source == str(tmp_path / "blob.ply")
    assert mesh.load_options == {"orient": "auto", "up": "y"}
    np.testing.assert_array_equal(mesh.rotation, old.rotation)
    np.testing.assert_array_equal(mesh.translation, [0.5, -0.25, 2.0])
    assert BakedMesh.from_polydata(mesh.baked).settings == SETTINGS
    np.testing.assert_array_equal(
        BakedMesh.from_polydata(mesh.baked).transfer, BakedMesh.from_polydata(old.baked).transfer
    )
    np.testing.assert_array_equal(fresh.light(), scene.light())  # same map, angles, lights


def test_a_corrupt_session_is_refused_naming_the_file(scene, tmp_path):
    bad = tmp_path / "bad.shvis.json"
    bad.write_text('{"version": 1, "meshes": [')
    with pytest.raises(ValueError, match=r"bad\.shvis\.json: not a session file \(not JSON"):
        load_session(bad, scene)
    bad.write_text(json.dumps({"version": 7}))
    with pytest.raises(ValueError, match="session version 7"):
        load_session(bad, scene)
    with pytest.raises(ValueError, match="nowhere.shvis.json: no such session file"):
        load_session(tmp_path / "nowhere.shvis.json", scene)
    assert scene.env_angles == (30.0, -10.0, 5.0) and len(scene.meshes) == 1  # untouched


def test_a_session_naming_a_missing_mesh_is_refused_and_changes_nothing(scene, tmp_path):
    out = tmp_path / "scene.shvis.json"
    save_session(out, scene)
    (tmp_path / "blob.ply").unlink()
    before = scene.snapshot()
    with pytest.raises(ValueError, match=r"scene\.shvis\.json: the mesh .*blob\.ply is missing"):
        load_session(out, scene)
    assert scene.snapshot() == before and len(scene.meshes) == 1


def test_shvis_view_opens_a_session_headless(scene, tmp_path):
    out = tmp_path / "scene.shvis.json"
    scene.set_visible(0, True)
    scene.set_display(mode="sh_ao", bent_normals=False)
    save_session(out, scene)
    shot = tmp_path / "window.png"
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    cmd = [sys.executable, "-m", "shvis.cli", "view", "--session", str(out)]
    res = subprocess.run(
        [*cmd, "--screenshot", str(shot)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    img = np.asarray(Image.open(shot).convert("RGB"))
    assert img.shape[0] > 500 and img.std() > 20
    (tmp_path / "blob.ply").unlink()
    res = subprocess.run(
        [*cmd, "--screenshot", str(tmp_path / "w.png")],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )
    assert res.returncode == 2
    assert "scene.shvis.json" in res.stderr and "blob.ply is missing" in res.stderr
    assert not (tmp_path / "w.png").exists()


def test_the_window_opens_a_session_with_its_camera_and_keeps_its_scene_on_a_bad_one(
    scene, window, errors, tmp_path
):
    good, bad = tmp_path / "scene.shvis.json", tmp_path / "bad.shvis.json"
    save_session(good, scene, CAMERA)
    bad.write_text("not json")
    before = window.model.meshes[0]
    assert not window.open_session(bad)
    assert (
        errors[-1][0] == "Cannot open session" and "bad.shvis.json: not a session" in errors[-1][1]
    )
    assert window.model.meshes == [before]  # the scene it had
    assert window.open_session(good)
    assert [m.name for m in window.model.meshes] == ["blob"]
    assert window.model.env_angles == (30.0, -10.0, 5.0)
    camera = window.camera()
    for key in CAMERA:
        np.testing.assert_allclose(camera[key], CAMERA[key], atol=1e-9)
    again = tmp_path / "again.shvis.json"
    assert window.save_session(again)
    saved, original = json.loads(again.read_text()), json.loads(good.read_text())
    assert saved.pop("camera") is not None and original.pop("camera") is not None
    assert saved == original
