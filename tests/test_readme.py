"""The README's commands, run as written (every ``shvis`` line of its "Try it" block)."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

README = Path(__file__).resolve().parents[1] / "README.md"


def try_it_commands() -> list[str]:
    text = README.read_text()
    block = re.search(r"## Try it.*?```sh\n(.*?)```", text, re.S)
    assert block, "the README lost its 'Try it' block"
    return [line for line in block.group(1).splitlines() if line.startswith("shvis ")]


def test_the_readme_commands_run_as_written(tmp_path):
    import os

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    commands = try_it_commands()
    assert len(commands) >= 4
    for line in commands:
        args = shlex.split(line)[1:]
        res = subprocess.run(
            [sys.executable, "-m", "shvis.cli", *args],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert res.returncode == 0, f"{line}\n{res.stderr}"
    # the promise the README makes about them: sh and sh_ao differ on an unshadowed+AO bake
    sh = np.asarray(Image.open(tmp_path / "out" / "demo-sh.png"), int)
    sh_ao = np.asarray(Image.open(tmp_path / "out" / "demo-sh_ao.png"), int)
    assert (np.abs(sh - sh_ao).max(axis=2) > 8).sum() > 500
