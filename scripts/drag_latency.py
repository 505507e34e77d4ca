"""Measures the web app's live drag: pointer move to re-solved pose drawn, as a user drags.

Start the server (``.venv/bin/sketchpose serve``), then run
``.venv/bin/python scripts/drag_latency.py [URL] [--drags 4]``. A fresh page in Debian's headless
chromium places the bundled drawing's marks ("Demo marks") and drags the left foot's mark 30
pointer steps, one frame apart, several times; the page's own timings (``window.__sketchpose``:
the API round trip, then compose and redraw) are printed per drag. The e2e test
(``tests/e2e/test_webapp.py``) measures the same inside the test sequence.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import sync_playwright


def _wait(page, expression: str, timeout_s: float = 20.0) -> None:
    end = time.monotonic() + timeout_s
    while not page.evaluate(expression):
        if time.monotonic() > end:
            raise SystemExit(f"drag_latency: timed out waiting for {expression}")
        time.sleep(0.03)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", nargs="?", default="http://127.0.0.1:8000/")
    parser.add_argument("--drags", type=int, default=4)
    args = parser.parse_args()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True)
        page = browser.new_context(viewport={"width": 1400, "height": 900}).new_page()
        try:
            page.goto(args.url)
        except PlaywrightError:
            raise SystemExit(
                f"drag_latency: no sketchpose server at {args.url}; start one with .venv/bin/sketchpose serve"
            ) from None
        idle = "() => window.__sketchpose && window.__sketchpose.idle"
        _wait(page, idle)
        page.click("text=Demo marks")
        time.sleep(0.3)
        _wait(page, idle)

        def state() -> dict:
            return json.loads(page.evaluate("() => JSON.stringify(window.__sketchpose.state)"))

        def client(xy: np.ndarray) -> tuple[float, float]:
            x, y = page.evaluate("(xy) => window.__sketchpose.imageToClient(xy)", xy.tolist())
            return x, y

        for drag in range(args.drags):
            s = state()
            start = np.array(next(m["xy"] for m in s["session"]["marks"] if m["joint"] == "LeftFoot"))
            step = np.array([30.0, -25.0]) * (1 if drag % 2 == 0 else -1)
            page.mouse.move(*client(start))
            page.mouse.down()
            for k in range(1, 31):
                page.mouse.move(*client(start + step * k / 30))
                page.wait_for_timeout(16)
            page.mouse.up()
            _wait(page, idle)
            timings = [t for t in state()["timings"][len(s["timings"]) :] if t["dragging"]]
            cols = []
            for key in ("total_ms", "request_ms", "draw_ms"):
                v = sorted(t[key] for t in timings)
                cols.append(f"{key} median {v[len(v) // 2]:.1f} p95 {v[int(0.95 * (len(v) - 1))]:.1f}")
            print(f"drag {drag + 1} ({len(timings)} re-poses): " + ", ".join(cols))
        browser.close()


if __name__ == "__main__":
    main()
