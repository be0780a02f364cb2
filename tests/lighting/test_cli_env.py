"""``shvis env info`` and ``shvis env convert`` end to end, through real files."""

import json
import subprocess
import sys

import numpy as np

from shvis.lighting import Environment


def shvis(*args):
    return subprocess.run(
        [sys.executable, "-m", "shvis.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_info_on_the_builtin_sky_reports_the_band_count():
    res = shvis("env", "info", "sky", "--json")
    assert res.returncode == 0, res.stderr
    info = json.loads(res.stdout)
    assert info["kind"] == "latlong" and info["resolution"] == [1024, 512]
    assert len(info["coefficients_rgb"]) == 25
    assert info["recommended_lmax_irradiance"]["lmax"] > 2  # the sun needs more than l = 2


def test_convert_round_trip(tmp_path):
    cube = tmp_path / "cube.exr"
    res = shvis("env", "convert", "sky", str(cube), "--to", "cube", "--size", "64")
    assert res.returncode == 0, res.stderr
    env = Environment.load(cube)
    assert env.kind == "cube" and env.resolution == (64, 64)
    back = tmp_path / "lat.exr"
    assert shvis("env", "convert", str(cube), str(back), "--to", "latlong").returncode == 0
    lat = Environment.load(back)
    assert lat.resolution == (256, 128)
    assert np.abs(lat.project(2) - env.project(2)).max() < 0.01 * np.abs(env.project(2)).max()


def test_bad_files_give_one_line_and_exit_2(tmp_path):
    res = shvis("env", "info", str(tmp_path / "missing.exr"))
    assert res.returncode == 2 and "missing.exr: no such file" in res.stderr
    (tmp_path / "junk.exr").write_text("junk")
    res = shvis("env", "info", str(tmp_path / "junk.exr"))
    assert res.returncode == 2 and "junk.exr: not an OpenEXR file" in res.stderr
    assert "Traceback" not in res.stderr


def test_lights_finds_the_builtin_sun():
    res = shvis("env", "lights", "sky", "--json")
    assert res.returncode == 0, res.stderr
    lights = json.loads(res.stdout)["lights"]
    assert len(lights) == 1
    sun = np.array([0.45, 0.6, 0.66]) / np.linalg.norm([0.45, 0.6, 0.66])  # synthetic.sun_sky
    assert np.degrees(np.arccos(np.clip(np.dot(lights[0]["direction"], sun), -1, 1))) < 0.5
    assert abs(lights[0]["radius_deg"] - 2.5) < 0.3
