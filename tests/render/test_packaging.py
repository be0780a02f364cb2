"""The GLSL sources ship inside the wheel and load from an installed, non-editable copy."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_shaders_load_from_an_installed_wheel(tmp_path):
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "-q",
            "-w",
            str(tmp_path / "dist"),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    wheel = next((tmp_path / "dist").glob("shvis-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    shipped = {Path(n).name for n in names if n.startswith("shvis/shaders/")}
    assert shipped == {p.name for p in (ROOT / "shaders").glob("*.glsl")}
    target = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
        capture_output=True,
    )
    code = (
        "import shvis, importlib.resources as r; from shvis.render.shaders import "
        "shader_source; print(shvis.__file__); "
        "print(r.files('shvis').joinpath('shaders', 'tonemap.glsl').is_file()); "
        "print(len(shader_source('sh_vertex_dec.glsl')))"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=tmp_path,
    ).stdout.split()
    assert out[0].startswith(str(target))  # the installed copy, not the checkout
    assert out[1] == "True" and int(out[2]) > 100
