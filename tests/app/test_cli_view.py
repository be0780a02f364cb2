"""``shvis view`` end to end in a child process (real Qt on the test session's Xvfb)."""

import os
import subprocess
import sys

import numpy as np
from PIL import Image

from shvis.lighting import synthetic as S
from shvis.mesh import generate as G


def view(*args, tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    return subprocess.run(
        [sys.executable, "-m", "shvis.cli", "view", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )


def test_view_a_mesh_under_an_exr_and_save_the_window(tmp_path):
    G.blob(3000, seed=4).save(tmp_path / "blob.ply")
    S.gradient().to_environment(128).save(tmp_path / "sky.exr")
    out = tmp_path / "window.png"
    res = view(
        str(tmp_path / "blob.ply"),
        "--env",
        str(tmp_path / "sky.exr"),
        "--screenshot",
        str(out),
        tmp_path=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape[0] > 500 and img.std() > 20
    # nothing written next to the input: only what we put there, plus the screenshot
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "blob.ply",
        "cache",
        "sky.exr",
        "window.png",
    ]


def test_view_with_a_bad_mesh_reports_and_fails(tmp_path):
    (tmp_path / "bad.obj").write_text("this is not an obj")
    res = view(
        str(tmp_path / "bad.obj"), "--screenshot", str(tmp_path / "w.png"), tmp_path=tmp_path
    )
    assert res.returncode == 2
    assert "Cannot open mesh" in res.stderr and "bad.obj" in res.stderr
    assert not (tmp_path / "w.png").exists()  # no picture of an empty workbench
    res = view(
        "--env",
        str(tmp_path / "missing.exr"),
        "--screenshot",
        str(tmp_path / "w.png"),
        tmp_path=tmp_path,
    )
    assert res.returncode == 2 and "missing.exr: no such file" in res.stderr
