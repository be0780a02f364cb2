"""``shvis render`` end to end: bake into the cache folder, screenshot, errors."""

import subprocess
import sys

import numpy as np
from PIL import Image

from shvis.mesh import generate as G


def run(*args, env):
    return subprocess.run(
        [sys.executable, "-m", "shvis.cli", "render", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )


def test_render_a_mesh_file_with_cache_reuse(tmp_path, monkeypatch):
    import os

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    G.blob(3000, seed=2).save(tmp_path / "blob.ply")
    out = tmp_path / "shot.png"
    res = run(
        str(tmp_path / "blob.ply"),
        "-o",
        str(out),
        "--rays",
        "16",
        "--size",
        "160x120",
        "--view",
        "+x",
        "--exposure",
        "-3",
        env=env,
    )
    assert res.returncode == 0, res.stderr
    img = np.asarray(Image.open(out))
    assert img.shape[:2] == (120, 160) and img.std() > 5
    cached = list((tmp_path / "cache" / "shvis" / "bakes").glob("*.vtp"))
    assert len(cached) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blob.ply", "cache", "shot.png"]
    mtime = cached[0].stat().st_mtime
    assert (
        run(
            str(tmp_path / "blob.ply"), "-o", str(out), "--rays", "16", "--size", "160x120", env=env
        ).returncode
        == 0
    )
    assert cached[0].stat().st_mtime == mtime  # reused, not re-baked


def test_render_errors(tmp_path):
    import os

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    res = run(str(tmp_path / "missing.obj"), "-o", str(tmp_path / "x.png"), env=env)
    assert res.returncode == 2 and "missing.obj: no such file" in res.stderr
    res = run("demo", "-o", str(tmp_path / "x.png"), "--mode", "wireframe", "--rays", "8", env=env)
    assert res.returncode == 2 and "unknown display mode" in res.stderr
    res = run("demo", "-o", str(tmp_path / "x.png"), "--size", "big", env=env)
    assert res.returncode == 2 and "WxH" in res.stderr


def test_no_opengl_is_a_clear_error_not_a_crash(tmp_path):
    import os

    env = {
        **os.environ,
        "XDG_CACHE_HOME": str(tmp_path / "cache"),
        "DISPLAY": "",
        "__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "no-such-vendor.json"),
    }
    res = run("demo", "-o", str(tmp_path / "x.png"), env=env)
    assert res.returncode == 2
    assert "no working OpenGL" in res.stderr and "apt-get install libegl1" in res.stderr
    assert not (tmp_path / "x.png").exists()
    assert not list((tmp_path / "cache").rglob("*.vtp"))  # nothing baked


def test_lmax_beyond_the_machine_is_refused_before_any_work(tmp_path):
    import os

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    out = tmp_path / "x.png"
    res = run("demo", "-o", str(out), "--lmax", "100", env=env)
    assert res.returncode == 2
    assert "lmax 100 needs 10201 coefficients" in res.stderr and "lmax <=" in res.stderr
    assert not out.exists() and not list((tmp_path / "cache").rglob("*.vtp"))
    res = run("demo", "-o", str(out), "--lmax", "40", "--rays", "4096", env=env)
    assert res.returncode == 2 and "SH multiply-adds per vertex" in res.stderr  # the bake's limit
    assert not out.exists()


def test_lobes_picture_limit(tmp_path):
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "shvis.cli",
            "demo",
            "--lobes",
            str(tmp_path / "l.png"),
            "--lmax",
            "100",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2 and "would draw 10201 lobes" in res.stderr
    assert not (tmp_path / "l.png").exists()
