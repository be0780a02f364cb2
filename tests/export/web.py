"""The three.js page of examples/web served to Debian's chromium, driven by Playwright.

``three`` is installed with ``npm ci`` from the page's lock file into the user cache
(``$XDG_CACHE_HOME/shvis/web/<lock hash>``), once; the page, that ``node_modules`` and the
test's models are served by a local ``http.server`` thread on 127.0.0.1. Playwright drives
the system ``chromium`` (``executable_path``; Playwright's own browsers are never
installed), headless, WebGL on SwiftShader. Missing npm or chromium fails with what to
install (``scripts/system-deps.sh`` installs both), never skips.
"""

from __future__ import annotations

import functools
import hashlib
import http.server
import os
import shutil
import subprocess
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

WEB = Path(__file__).resolve().parents[2] / "examples" / "web"
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def _required(program: str) -> str:
    found = shutil.which(program)
    if found is None:
        pytest.fail(
            f"{program} is not installed: the glTF viewer tests need it "
            "(run scripts/system-deps.sh as root, or apt-get install npm chromium)"
        )
    return found


def chromium_path() -> str:
    """The system chromium (Debian's package), or a failed test saying what to install."""
    return _required("chromium")


def node_modules() -> Path:
    """``node_modules`` of examples/web installed by ``npm ci`` into the user cache."""
    npm = _required("npm")
    lock = (WEB / "package-lock.json").read_bytes()
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "shvis" / "web"
    target = base / hashlib.sha256(lock).hexdigest()[:16]
    if (target / "node_modules" / "three" / "package.json").exists():
        return target / "node_modules"
    base.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=".npm-", dir=base))
    for name in ("package.json", "package-lock.json"):
        shutil.copy(WEB / name, work / name)
    res = subprocess.run(
        [npm, "ci", "--ignore-scripts", "--no-audit", "--no-fund"],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if res.returncode != 0:
        shutil.rmtree(work, ignore_errors=True)
        pytest.fail(f"npm ci of examples/web failed:\n{res.stderr}")
    try:
        work.rename(target)  # another run may have finished first: keep its copy
    except OSError:
        shutil.rmtree(work, ignore_errors=True)
    return target / "node_modules"


class _Handler(http.server.SimpleHTTPRequestHandler):
    """examples/web at /, the cached node_modules at /node_modules/, models at /model/."""

    def __init__(self, *args, modules: Path, models: Path, **kwargs):
        self.modules, self.models = modules, models
        super().__init__(*args, directory=str(WEB), **kwargs)

    def translate_path(self, path: str) -> str:
        local = super().translate_path(path)
        relative = Path(local).relative_to(WEB)
        for prefix, root in (("node_modules", self.modules), ("model", self.models)):
            if relative.parts[:1] == (prefix,):
                return str(root.joinpath(*relative.parts[1:]))
        return local

    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass


@contextmanager
def serve(models: Path) -> Iterator[str]:
    """The page's base URL, served from a thread until the block ends."""
    handler = functools.partial(_Handler, modules=node_modules(), models=models)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()
