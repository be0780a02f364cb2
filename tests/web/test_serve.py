"""``shvis serve`` in a real chromium: the page's picture is ``shvis render``'s.

Oracle: ``shvis render`` of the same baked mesh at the same size, view (``iso``),
exposure and lmax -- a separate offscreen plotter built by
:func:`shvis.render.scene.build_scene`, not the server's. Tolerance: the browser shows the
server's JPEG (quality 100), so the mean absolute difference stays under one 8-bit level
and the 99th percentile under four (measured here: 0.3 and 2); the picture of the lmax
before a change misses the 99th-percentile bound (7 levels here; asserted, so the
tolerance catches a control that does not reach the renderer).
"""

import numpy as np
import pytest
from PIL import Image

from shvis.cli import main
from tests.web.conftest import SIZE
from tests.web.page import new_picture, open_page, picture, shown_lmax, status

pytestmark = pytest.mark.render

MEAN_LEVELS = 1.0
P99_LEVELS = 4.0


def rendered(vtp, tmp_path, lmax: int) -> np.ndarray:
    out = tmp_path / f"render-lmax{lmax}.png"
    args = ["render", str(vtp), "-o", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}"]
    assert main([*args, "--exposure", "0", "--lmax", str(lmax)]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


def difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    assert a.shape == b.shape, (a.shape, b.shape)
    d = np.abs(a.astype(int) - b.astype(int))
    return float(d.mean()), float(np.percentile(d, 99))


def assert_matches(shown: np.ndarray, reference: np.ndarray) -> None:
    mean, p99 = difference(shown, reference)
    assert mean < MEAN_LEVELS and p99 < P99_LEVELS, (mean, p99)


def test_page_shows_the_render(server, browser, baked_vtp, tmp_path):
    _, url, _ = server
    page = open_page(browser, url)
    lmax = shown_lmax(page)
    shown = picture(page)
    assert shown.shape == (SIZE[1], SIZE[0], 3)
    assert_matches(shown, rendered(baked_vtp, tmp_path, lmax))
    page.context.close()


def test_lmax_slider_changes_server_state_and_picture(server, browser, baked_vtp, tmp_path):
    _, url, _ = server
    page = open_page(browser, url)
    before_lmax, before = shown_lmax(page), picture(page)
    key = "ArrowLeft" if before_lmax > 0 else "ArrowRight"
    page.locator(".shvis-lmax [role=slider]").press(key)
    after = new_picture(page, before)
    page.wait_for_function(
        f"!document.querySelector('#shvis-status').textContent.startsWith('lmax {before_lmax} ')"
    )
    after_lmax = shown_lmax(page)  # the status line is set from the server's model
    assert abs(after_lmax - before_lmax) == 1, status(page)
    after = picture(page)  # the last picture, once the status has followed
    assert_matches(after, rendered(baked_vtp, tmp_path, after_lmax))
    mean, p99 = difference(after, rendered(baked_vtp, tmp_path, before_lmax))
    assert p99 > P99_LEVELS, (mean, p99)  # the old lmax's picture would fail the match
    page.context.close()


def test_two_clients_share_the_scene_and_survive_a_close(server, browser, baked_vtp, tmp_path):
    proc, url, lines = server
    first, second = open_page(browser, url), open_page(browser, url)
    assert picture(first).shape == picture(second).shape == (SIZE[1], SIZE[0], 3)
    lmax, old = shown_lmax(second), picture(second)
    key = "ArrowLeft" if lmax > 0 else "ArrowRight"
    first.locator(".shvis-lmax [role=slider]").press(key)
    new_picture(second, old)  # the other client gets the new picture too
    second.wait_for_function(
        f"!document.querySelector('#shvis-status').textContent.startsWith('lmax {lmax} ')"
    )
    moved = shown_lmax(second)
    first.context.close()
    assert proc.poll() is None, "".join(lines)
    third = open_page(browser, url)  # a client after the close still gets pictures
    assert shown_lmax(third) == moved
    assert_matches(picture(third), rendered(baked_vtp, tmp_path, moved))
    assert proc.poll() is None, "".join(lines)
    second.context.close()
    third.context.close()
