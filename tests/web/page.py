"""The served page as a test sees it: open it, read its status line, grab the view."""

import io
import time

import numpy as np
from PIL import Image

#: Seconds a page may take to show its first picture, or a new one after a change.
PICTURE_TIMEOUT = 60.0


def open_page(browser, url: str):
    """A new page (its own browser context) showing the view's first picture."""
    page = browser.new_context(viewport={"width": 1280, "height": 800}).new_page()
    page.goto(url)
    page.wait_for_selector("#shvis-view img[src^='blob:']", timeout=PICTURE_TIMEOUT * 1000)
    page.wait_for_function(
        "document.querySelector('#shvis-status').textContent.includes('lmax')",
        timeout=PICTURE_TIMEOUT * 1000,
    )
    return page


def status(page) -> str:
    """The status line under the view (the server's model, set back after each change)."""
    return page.inner_text("#shvis-status")


def shown_lmax(page) -> int:
    """The lmax the status line reports."""
    return int(status(page).split("·")[0].split()[1])


def picture(page) -> np.ndarray:
    """The view's image element as (H, W, 3) uint8, as the browser shows it."""
    shot = page.locator("#shvis-view img").screenshot()
    return np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"))


def new_picture(page, old: np.ndarray, timeout: float = PICTURE_TIMEOUT) -> np.ndarray:
    """The view's image once it differs from ``old`` (AssertionError after ``timeout`` s)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = picture(page)
        if now.shape != old.shape or np.any(now != old):
            return now
        time.sleep(0.1)
    raise AssertionError(f"the view showed no new picture within {timeout} s")
