"""``examples/notebook.ipynb`` runs top to bottom in a real IPython kernel; ``shvis.show``.

The notebook is executed by nbclient in a fresh kernel (this interpreter, the worktree on
``PYTHONPATH``) in a temporary folder, where its bake cell saves ``blob.vtp``. Oracles:
the ``show`` cell's PNG against ``shvis render blob.vtp`` at the same size and exposure (a
separate process's plotter; both lossless PNG, so held to a mean under a quarter of an
8-bit level and a p99 of at most one: measured 0 and 0, and 0.62 and 7 for the picture at
one band less); the ``error`` cell against a colour test (its error colour map
has hues, the ``sh_ao`` picture of a white blob under the sky is grey); the chart against
matplotlib's first two marker colours (one per model family: pure SH, one light + SH).
Measured: the error picture has 19 % coloured pixels, the sh_ao one none.
"""

import base64
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from urllib.error import URLError
from urllib.request import urlopen

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient
from PIL import Image

from shvis.bake import bake
from shvis.cli import main
from shvis.mesh.generate import blob
from shvis.web.notebook import show
from tests.web.page import new_picture, open_page, shown_lmax
from tests.web.page import picture as picture_of

pytestmark = pytest.mark.render

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "examples" / "notebook.ipynb"
#: Seconds one cell may run (the whole notebook takes about 20 s here).
CELL_TIMEOUT = 120
#: The ``show`` cell's picture size (width, height) and exposure, as the notebook sets them.
SIZE = (320, 240)
#: matplotlib's first two cycle colours: the pure-SH and the one-light markers.
MARKER_COLOURS = ((0x1F, 0x77, 0xB4), (0xFF, 0x7F, 0x0E))
#: The live page shows JPEGs (quality 100): :mod:`tests.web.test_serve`'s tolerance.
SERVE_MEAN_LEVELS = 1.0
SERVE_P99_LEVELS = 4.0
MEAN_LEVELS = 0.25
P99_LEVELS = 1.0


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The notebook after a run and the folder it ran in, its kernel kept up (the live page)."""
    folder = tmp_path_factory.mktemp("notebook")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(
        notebook, timeout=CELL_TIMEOUT, resources={"metadata": {"path": str(folder)}}
    )
    client.reset_execution_trackers()
    with client.setup_kernel(env=dict(os.environ, PYTHONPATH=str(ROOT))):
        for index, cell in enumerate(notebook.cells):  # a cell's error raises here
            client.execute_cell(cell, index, execution_count=client.code_cells_executed + 1)
        yield notebook, folder, client


def tagged(notebook, tag: str):
    """The one cell carrying ``tag`` in its metadata."""
    (cell,) = [c for c in notebook.cells if tag in c.metadata.get("tags", [])]
    return cell


def picture(cell) -> np.ndarray:
    """The cell's one PNG output as an RGB array."""
    (png,) = [o.data["image/png"] for o in cell.outputs if "image/png" in o.get("data", {})]
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(png))).convert("RGB"))


def not_blank(image: np.ndarray) -> bool:
    """More than 5 % of the pixels differ from the top-left corner's by over 16 levels."""
    differs = np.abs(image.astype(int) - image[0, 0].astype(int)).max(axis=2) > 16
    return differs.mean() > 0.05


def coloured_share(image: np.ndarray) -> float:
    """The share of pixels whose channels spread over 40 levels (not grey)."""
    return float((np.ptp(image.astype(int), axis=2) > 40).mean())


def test_committed_notebook_has_no_outputs():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


def rendered(vtp: Path, out: Path, lmax: int) -> np.ndarray:
    """``shvis render`` of ``vtp`` at :data:`SIZE`, exposure 0 and ``lmax``."""
    args = ["render", str(vtp), "-o", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}"]
    assert main([*args, "--exposure", "0", "--lmax", str(lmax)]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


def levels(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean and 99th percentile of the absolute 8-bit difference."""
    assert a.shape == b.shape, (a.shape, b.shape)
    d = np.abs(a.astype(int) - b.astype(int))
    return float(d.mean()), float(np.percentile(d, 99))


def test_show_cell_is_shvis_render(executed, tmp_path):
    notebook, folder, _ = executed
    shown = picture(tagged(notebook, "show"))
    assert shown.shape == (SIZE[1], SIZE[0], 3)
    assert not_blank(shown)
    mean, p99 = levels(shown, rendered(folder / "blob.vtp", tmp_path / "render.png", 2))
    assert mean < MEAN_LEVELS and p99 <= P99_LEVELS, (mean, p99)


def test_live_cell_serves_the_page_from_the_kernel(executed, browser, tmp_path):
    notebook, folder, client = executed
    cell = tagged(notebook, "live")
    (frame,) = [o.data["text/html"] for o in cell.outputs if "text/html" in o.get("data", {})]
    url = re.search(r'src="(http://127\.0\.0\.1:\d+/)"', frame).group(1)
    vtp = folder / "blob.vtp"
    page = open_page(browser, url)
    assert shown_lmax(page) == 2
    mean, p99 = levels(picture_of(page), rendered(vtp, tmp_path / "lmax2.png", 2))
    assert mean < SERVE_MEAN_LEVELS and p99 < SERVE_P99_LEVELS, (mean, p99)
    before = picture_of(page)
    page.locator(".shvis-lmax [role=slider]").press("ArrowLeft")  # the kernel's model moves
    new_picture(page, before)
    page.wait_for_function(
        "document.querySelector('#shvis-status').textContent.startsWith('lmax 1 ')"
    )
    mean, p99 = levels(picture_of(page), rendered(vtp, tmp_path / "lmax1.png", 1))
    assert mean < SERVE_MEAN_LEVELS and p99 < SERVE_P99_LEVELS, (mean, p99)
    page.context.close()
    notebook.cells.append(nbformat.v4.new_code_cell("live.close()"))
    client.execute_cell(notebook.cells[-1], len(notebook.cells) - 1)  # an error raises here
    with pytest.raises(URLError):  # closed: the port no longer answers
        for _ in range(50):
            urlopen(url, timeout=5).close()
            time.sleep(0.1)


def test_error_cell_shows_the_error_colours(executed):
    notebook, _, _ = executed
    cell = tagged(notebook, "error")
    (caption,) = [o.data["text/plain"] for o in cell.outputs if "text/plain" in o.get("data", {})]
    assert "· error ·" in caption
    grey, coloured = picture(tagged(notebook, "show")), picture(cell)
    assert coloured_share(grey) < 0.01 < 0.1 < coloured_share(coloured)


def test_chart_cell_draws_both_model_families(executed):
    notebook, _, _ = executed
    chart = picture(tagged(notebook, "chart")).astype(int)
    for colour in MARKER_COLOURS:  # measured: about 300 and 400 pixels
        assert (np.abs(chart - colour).max(axis=2) < 30).sum() > 100, colour


def test_show_refuses_bad_input_by_name():
    with pytest.raises(ValueError, match="no 'sh_transfer': bake it first"):
        show(blob(200, seed=1))
    baked = bake(blob(200, seed=1), lmax=1, mode="unshadowed")
    with pytest.raises(ValueError, match="holds lmax 1, not 3"):
        show(baked, lmax=3)
    with pytest.raises(ValueError, match="unknown display mode 'nonsense'"):
        show(baked, mode="nonsense")
    with pytest.raises(ValueError, match="unknown view 'top'"):
        show(baked, view="top")


def test_show_is_public_and_lazy():
    code = (
        "import sys, shvis; assert 'shvis.web.notebook' not in sys.modules; "
        "from shvis.web.notebook import show; assert shvis.show is show"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=60)
