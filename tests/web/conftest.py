"""``shvis serve`` in a subprocess and Debian's chromium driven by Playwright, per module.

The server is started on a free port (``--port 0``; the URL is read from the line it
prints) on a small blob baked here, at a fixed exposure so that ``shvis render`` can draw
the same picture; it is stopped when the module ends. Chromium is the system one
(:func:`tests.export.web.chromium_path`), headless.
"""

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from shvis.bake import bake
from shvis.bake.cache import save_baked
from shvis.mesh.generate import blob
from tests.export.web import CHROMIUM_ARGS, chromium_path

ROOT = Path(__file__).resolve().parents[2]
#: The view's size in pixels (width, height), on the page and in ``shvis render``.
SIZE = (320, 240)
#: Seconds a server may take to bake nothing (the .vtp is baked) and listen.
START_TIMEOUT = 120


@pytest.fixture(scope="module")
def baked_vtp(tmp_path_factory):
    """A cavity blob (about 1500 vertices) baked shadowed at lmax 2, 32 rays."""
    path = tmp_path_factory.mktemp("bakes") / "blob-shadowed.vtp"
    return save_baked(bake(blob(1500, seed=7), lmax=2, mode="shadowed", rays=32), path)


@pytest.fixture(scope="module")
def server(baked_vtp):
    """The running ``shvis serve`` process and its URL."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "shvis.cli", "serve", str(baked_vtp), "--port", "0"]
    cmd += ["--size", f"{SIZE[0]}x{SIZE[1]}", "--exposure", "0"]
    proc = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines: list[str] = []
    found = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("serving "):
                found.set()

    threading.Thread(target=read, daemon=True).start()
    try:
        if not found.wait(START_TIMEOUT):
            pytest.fail(f"shvis serve printed no URL in {START_TIMEOUT} s:\n{''.join(lines)}")
        url = next(line for line in lines if line.startswith("serving ")).split()[1]
        yield proc, url, lines
    finally:
        proc.terminate()
        proc.wait(timeout=30)


@pytest.fixture(scope="module")
def browser():
    """Headless system chromium."""
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=chromium_path(), args=CHROMIUM_ARGS, headless=True
        )
        yield browser
        browser.close()
