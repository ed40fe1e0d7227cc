"""Headless Chromium for the page tests (imported as ``view_browser``): Debian's
``chromium`` driven by playwright-python (playwright's own browser download is not used).
Pages are opened from file:// and must draw without console errors."""
from __future__ import annotations

import shutil
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-gpu-sandbox", "--disable-dev-shm-usage"]


def need_browser():
    """Skip (with the reason) when no chromium or no playwright is installed."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium; .ci/run does it)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        pytest.skip("playwright is not installed (pip install playwright; no browser download"
                    " needed: the system chromium is used)")


@contextmanager
def browser():
    need_browser()
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


class OpenPage:
    """A page opened from file:// with its console errors and uncaught exceptions."""

    def __init__(self, b, path: Path, width: int = 1200, height: int = 900):
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page = b.new_page(viewport={"width": width, "height": height})
        self.page.on("console", lambda m: self.errors.append(f"console.{m.type}: {m.text}")
                     if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(Path(path).resolve().as_uri())
        n = self.page.eval_on_selector_all(".plot", "els => els.length")
        self.page.wait_for_function(
            f"document.querySelectorAll('.plot[data-ready=\"1\"]').length == {n}", timeout=60_000)
        self.page.wait_for_timeout(300)
        self.plots = n

    def shot(self, selector: str) -> np.ndarray:
        """A screenshot of the element as an (h, w, 3) uint8 array."""
        import io
        import matplotlib.image as mpimg
        png = self.page.locator(selector).first.screenshot()
        img = mpimg.imread(io.BytesIO(png), format="png")
        return (np.asarray(img)[..., :3] * 255).astype(np.uint8)


def foreign_requests(requests: list[str]) -> list[str]:
    """Requests for anything but the page's own file (an offline page fetches nothing)."""
    return [u for u in requests if not u.startswith("file://") and not u.startswith("data:")]


def non_background_share(img: np.ndarray) -> float:
    """Share of pixels that differ from the most common colour (the background)."""
    flat = img.reshape(-1, 3).astype(np.int32)
    keys = flat[:, 0] * 65536 + flat[:, 1] * 256 + flat[:, 2]
    values, counts = np.unique(keys, return_counts=True)
    bg = values[np.argmax(counts)]
    return float(np.mean(keys != bg))
