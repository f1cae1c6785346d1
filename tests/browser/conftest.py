"""A real browser on the live Meshcat page: Debian's Chromium (installed by `make install`)
driven by Playwright (pip package playwright; its driver only: nothing is downloaded, the
browser is the system's /usr/bin/chromium).

Fixture `meshcat_browser` gives a MeshcatPage factory: open(url) loads a live Meshcat page and
the helpers read the page's three.js scene tree, press keys like a person holding them, click
the page's buttons and inject a gamepad.
"""

from __future__ import annotations

import shutil
import time
from typing import Iterable

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# WebGL through SwiftShader (no GPU here), no background network.
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"]

# Every node of the page's scene tree (to depth 6) and the meshes / points / lines under it.
_TREE_JS = """() => { const out = {};
  function count(o) { let n = 0; o.traverse(x => { if (x.isMesh || x.isPoints || x.isLine) n++; }); return n; }
  function walk(node, path, depth) { if (depth > 6) return;
    for (const [k, ch] of Object.entries(node.children)) { const p = path + '/' + k; out[p] = count(ch.object);
      walk(ch, p, depth + 1); } }
  walk(viewer.scene_tree, '', 0); return out; }"""

# A standard-mapping gamepad whose axes and buttons the test sets (window.__pad), returned by
# navigator.getGamepads() as a connected pad would be.
GAMEPAD_INIT_JS = """
window.__pad = {index: 0, id: 'test pad (STANDARD GAMEPAD)', connected: true, mapping: 'standard',
  timestamp: 0, axes: [0, 0, 0, 0],
  buttons: Array.from({length: 17}, () => ({pressed: false, touched: false, value: 0}))};
navigator.getGamepads = () => [window.__pad, null, null, null];
"""


class MeshcatPage:
    """One live Meshcat page in the browser."""

    def __init__(self, page) -> None:
        self.page = page
        self.errors: list[str] = []
        page.on("pageerror", lambda e: self.errors.append(str(e)))

    def open(self, url: str, timeout: float = 60.0) -> None:
        self.page.goto(url, timeout=timeout * 1e3)
        self.page.wait_for_function("() => typeof viewer !== 'undefined'", timeout=timeout * 1e3)

    def scene(self) -> dict[str, int]:
        """{scene-tree path: meshes, points and lines under it}."""
        return self.page.evaluate(_TREE_JS)

    def wait_for_paths(self, paths: Iterable[str], timeout: float = 60.0) -> dict[str, int]:
        """Waits until every path is on the page with at least one mesh; returns the scene.
        Fails naming the missing paths."""
        paths = list(paths)
        deadline = time.monotonic() + timeout
        while True:
            tree = self.scene()
            missing = [p for p in paths if tree.get(p, 0) == 0]
            if not missing:
                return tree
            if time.monotonic() > deadline:
                raise AssertionError(f"not on the live page after {timeout:.0f} s: {missing[:10]}"
                                     f" ({len(missing)} of {len(paths)})")
            time.sleep(0.5)

    def triangles_rendered(self) -> int:
        return int(self.page.evaluate("() => viewer.renderer.info.render.triangles"))

    def open_controls(self) -> None:
        closed = self.page.get_by_text("Open Controls", exact=True)
        if closed.count():
            closed.first.click()

    def wait_for_control(self, label: str, timeout: float = 60.0) -> None:
        self.page.get_by_text(label, exact=True).first.wait_for(timeout=timeout * 1e3)

    def click(self, label: str) -> None:
        """Clicks the page's button (a Meshcat control) labelled `label`."""
        self.open_controls()
        self.page.get_by_text(label, exact=True).first.click()

    def hold_key(self, key: str, seconds: float, repeat: float = 0.05) -> None:
        """Holds `key` as a browser does: one keydown, then auto-repeated keydowns every `repeat`
        s, then the keyup."""
        kb = self.page.keyboard
        end = time.monotonic() + seconds
        kb.down(key)
        while True:
            time.sleep(repeat)
            if time.monotonic() >= end:
                break
            kb.down(key)        # a held key's auto-repeat (KeyboardEvent.repeat)
        kb.up(key)

    def set_gamepad(self, axes=None, buttons: dict[int, float] | None = None) -> None:
        """Sets the injected gamepad's axes (4) and button values (GAMEPAD_INIT_JS)."""
        self.page.evaluate("([axes, buttons]) => { if (axes) window.__pad.axes = axes;"
                           " for (const [i, v] of Object.entries(buttons)) window.__pad.buttons[i] ="
                           " {pressed: v > 0.5, touched: v > 0, value: v};"
                           " window.__pad.timestamp = performance.now(); }",
                           [list(axes) if axes is not None else None, {str(k): v for k, v in (buttons or {}).items()}])


@pytest.fixture
def meshcat_browser():
    """A factory of MeshcatPage in one headless Chromium: meshcat_browser(gamepad=False)."""
    if CHROMIUM is None:
        pytest.fail("chromium is not installed (`make install` installs the Debian package)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        pages: list[MeshcatPage] = []

        def new_page(gamepad: bool = False) -> MeshcatPage:
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            if gamepad:
                page.add_init_script(GAMEPAD_INIT_JS)
            p = MeshcatPage(page)
            pages.append(p)
            return p

        try:
            yield new_page
        finally:
            browser.close()
