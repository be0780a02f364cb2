"""Every script in examples/ runs to the end (they are documentation that must not rot)."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    args = [sys.executable, str(script)]
    if script.name == "latlong_frame.py":
        args.append(str(tmp_path / "frame.png"))
    if script.name == "bake_and_render.py":
        args.append(str(tmp_path / "shots"))
    res = subprocess.run(args, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
