"""A screenshot of a replay page (``fopid view DIR`` / ``fopid simulate`` write ``replay.html``) in
headless Debian chromium through playwright: the README's picture of the page.

Regenerate the README's picture (docs/replay.md)::

    cargo run --release -- simulate --scenario square_obstacles --out results/square_obstacles
    target/venv/bin/python tests/python/replay_screenshot.py \\
        results/square_obstacles/replay.html docs/img/replay.png --at 40

``test_replay.py`` runs the same function into its own temporary folder. The browser is
``--chromium``, else ``$FOPID_CHROMIUM``, else ``chromium`` on PATH
(``tests/python/setup-chromium`` installs it).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil

from playwright.sync_api import Browser, Playwright, sync_playwright

# The picture's viewport, CSS pixels: the world view, the side panel and the first plots.
WIDTH, HEIGHT = 1280, 1000


def chromium_path(given: str | None = None) -> str:
    """The chromium executable: ``given``, else $FOPID_CHROMIUM, else ``chromium`` on PATH."""
    path = given or os.environ.get("FOPID_CHROMIUM") or shutil.which("chromium")
    if not path or not pathlib.Path(path).is_file():
        raise SystemExit(
            "no chromium: run tests/python/setup-chromium (Debian: apt-get install chromium) "
            "or pass --chromium PATH"
        )
    return path


def launch(p: Playwright, chromium: str | None = None) -> Browser:
    """Headless chromium, Debian's binary (playwright downloads no browser here)."""
    return p.chromium.launch(executable_path=chromium_path(chromium), headless=True)


def screenshot(browser: Browser, page_html: pathlib.Path, out: pathlib.Path, at: float | None) -> dict:
    """Open ``page_html`` from disk, seek to ``at`` s (default: the middle of the run), write
    the page as a PNG to ``out`` and return the page's state there."""
    page = browser.new_page(viewport={"width": WIDTH, "height": HEIGHT})
    try:
        page.goto(page_html.resolve().as_uri())
        page.wait_for_function("window.replay && window.replay.ready")
        if at is None:
            at = page.evaluate("(() => { const t = replay.data.rows.time; return (t[0] + t[t.length - 1]) / 2; })()")
        state = page.evaluate("t => replay.seek(t)", at)
        out.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(out), full_page=True)
        return state
    finally:
        page.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("page", type=pathlib.Path, help="a replay.html")
    parser.add_argument("out", type=pathlib.Path, help="the PNG to write")
    parser.add_argument("--at", type=float, help="the time shown, s (default: mid-run)")
    parser.add_argument("--chromium", help="the chromium executable")
    args = parser.parse_args()
    if not args.page.is_file():
        raise SystemExit(f"{args.page}: no such file (fopid view DIR writes it)")
    with sync_playwright() as p:
        browser = launch(p, args.chromium)
        state = screenshot(browser, args.page, args.out, args.at)
        browser.close()
    print(f"{args.out}: t = {state['t']} s")


if __name__ == "__main__":
    main()
