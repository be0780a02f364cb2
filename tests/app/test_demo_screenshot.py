"""The demo's whole-window screenshot against its cached image (the main job's output).

Regenerate after an intended change, from an empty folder (no settings or bakes of an
earlier run)::

    cd $(mktemp -d) && xvfb-run -a -s "-screen 0 1920x1200x24" \
        shvis demo --screenshot $REPO/tests/app/image_cache/workbench.png
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

CACHED = Path(__file__).parent / "image_cache" / "workbench.png"

#: Two runs differ only in the status bar's frame time (about 120 pixels); a changed
#: panel or view changes tens of thousands. Allowed: 0.5 % of pixels off by > 32 levels.
MAX_CHANGED_FRACTION = 0.005


def test_demo_screenshot_matches_the_cache(tmp_path):
    out = tmp_path / "workbench.png"
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "demo", "--screenshot", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    assert str(out) in res.stdout
    got = np.asarray(Image.open(out).convert("RGB"))
    want = np.asarray(Image.open(CACHED).convert("RGB"))
    assert got.shape == want.shape
    diff = np.abs(got.astype(int) - want).max(axis=2) > 32
    Image.fromarray((diff * 255).astype(np.uint8)).save(tmp_path / "diff.png")
    changed = diff.mean()
    assert changed < MAX_CHANGED_FRACTION
