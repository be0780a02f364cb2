"""The three.js page of examples/web in a real chromium: the colours it draws are shvis'.

Each vertex is drawn as one pixel of its own by the page's ``probe`` (the view's own unlit
material and the glTF's attributes) and read back with ``gl.readPixels``; the oracle is the
CPU: ``albedo pi T . L`` tonemapped (linear, clamped, sRGB) to 8 bits by
:func:`shvis.lighting.tonemap.tonemap`, with ``L`` from ``Environment.project`` of the map
itself, or of the map turned by ``Ry(yaw)`` (``Environment.rotated``) for the relit view --
never the page's own rotation nor the exported colours. Tolerance: two 8-bit levels.

One page load serves the module (a load costs seconds on SwiftShader): it opens with the
yaw, view and exposure in its URL and is probed at once; later tests move its controls.
"""

import io
import json

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import sync_playwright

from shvis.bake.baked import BakedMesh
from shvis.bake.cache import load_baked
from shvis.cli import main
from shvis.lighting.tonemap import to_uint8, tonemap
from shvis.sh.euler import euler_yaw_pitch_roll
from tests.export.web import CHROMIUM_ARGS, chromium_path, serve

ALBEDO = (0.9, 0.7, 0.5)
LEVELS = 2
URL_YAW = 75.0


@pytest.fixture(scope="module")
def baked(shadowed_vtp):
    return BakedMesh.from_polydata(load_baked(shadowed_vtp))


def cpu_colors(baked, env, exposure):
    irradiance = np.pi * np.asarray(baked.transfer, np.float64) @ env.project(baked.lmax)
    linear = np.maximum(irradiance, 0.0) * np.array(ALBEDO)
    return to_uint8(tonemap(linear, exposure, operator="linear"))


@pytest.fixture(scope="module")
def exposure(baked, sky):
    """EV putting the 90th percentile of the colours at 1: most vertices unclipped."""
    linear = np.pi * np.asarray(baked.transfer, np.float64) @ sky.project(baked.lmax)
    return float(-np.log2(np.percentile(np.maximum(linear, 0) * np.array(ALBEDO), 90)))


@pytest.fixture(scope="module")
def page(tmp_path_factory, shadowed_vtp, exposure):
    models = tmp_path_factory.mktemp("models")
    albedo = ",".join(map(str, ALBEDO))
    out = models / "blob.glb"
    assert main(["export", str(shadowed_vtp), "-o", str(out), "--albedo", albedo]) == 0
    chromium = chromium_path()
    with serve(models) as url, sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=chromium, args=CHROMIUM_ARGS, headless=True
        )
        page = browser.new_page()
        errors = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(
            f"{url}index.html?model=model/blob.glb&view=relit&yaw={URL_YAW}&exposure={exposure}"
        )
        try:
            page.evaluate("async () => { await window.shvisViewer.ready; }")
        except Exception as exc:  # the page's own message, e.g. a shader that did not compile
            pytest.fail(f"the page did not load: {exc}; page errors: {errors}")
        yield page
        browser.close()


@pytest.fixture(scope="module")
def at_load(page):
    """Both probes as the page opened (yaw, view and exposure from its URL)."""
    return {view: probe(page, view) for view in ("baked", "relit")}


def probe(page, view):
    rgba = page.evaluate(f"async () => (await window.shvisViewer.ready).probe({json.dumps(view)})")
    rgba = np.asarray(rgba, np.uint8).reshape(-1, 4)
    assert (rgba[:, 3] == 255).all(), "a vertex's pixel was not drawn"
    return rgba[:, :3]


def set_control(page, name, value):
    page.evaluate(
        """([name, value]) => {
          const input = document.getElementById(name);
          input.value = value;
          input.dispatchEvent(new Event('input'));
        }""",
        [name, str(value)],
    )


def canvas(page):
    png = page.locator("#canvas").screenshot(type="png")
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), int)


def assert_levels(drawn, expected):
    assert drawn.shape == expected.shape
    diff = np.abs(drawn.astype(int) - expected.astype(int))
    worst = int(diff.max(axis=1).argmax())
    assert diff.max() <= LEVELS, (
        f"{(diff.max(axis=1) > LEVELS).sum()} vertices off by more than {LEVELS} levels; "
        f"worst: vertex {worst} drew {drawn[worst]}, the CPU says {expected[worst]}"
    )


def test_the_baked_view_draws_the_cpu_colours(at_load, baked, sky, exposure):
    expected = cpu_colors(baked, sky, exposure)
    assert len(np.unique(expected[:, 0])) > 60  # a range of levels, not a flat picture
    assert_levels(at_load["baked"], expected)


def test_the_relit_view_at_the_url_yaw_draws_the_turned_map(at_load, baked, sky, exposure):
    turned = sky.rotated(euler_yaw_pitch_roll(URL_YAW, 0.0, 0.0))
    expected = cpu_colors(baked, turned, exposure)
    assert_levels(at_load["relit"], expected)
    unturned = cpu_colors(baked, sky, exposure).astype(int)  # the turn shows
    assert (np.abs(expected.astype(int) - unturned).max(axis=1) > 10).mean() > 0.2


@pytest.mark.parametrize("yaw", [-140.0, 0.0])
def test_the_yaw_slider_relights(page, at_load, baked, sky, exposure, yaw):
    set_control(page, "yaw", yaw)
    expected = cpu_colors(baked, sky.rotated(euler_yaw_pitch_roll(yaw, 0.0, 0.0)), exposure)
    assert_levels(probe(page, "relit"), expected)


def test_baked_and_relit_views_agree_at_yaw_0(page, at_load):
    set_control(page, "yaw", 0)
    shots = {}
    for view in ("baked", "relit"):
        set_control(page, "view", view)
        shots[view] = canvas(page)
    background = (shots["baked"] == shots["baked"][0, 0]).all(axis=2)
    assert 0.1 < 1 - background.mean() < 0.9  # the mesh fills part of the view
    assert np.abs(shots["baked"] - shots["relit"]).max() <= LEVELS
