"""How fast the web app opens: fresh pages in headless Chromium against a running
``sketchpose serve``, the time to the load event and to the app's state being ready
(``window.__sketchpose``). A measurement tool, not part of the product:

    .venv/bin/sketchpose serve --port 8765 &
    .venv/bin/python scripts/page_load.py http://127.0.0.1:8765/ --pages 6
"""

from __future__ import annotations

import argparse
import statistics
import time

from playwright.sync_api import sync_playwright


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", nargs="?", default="http://127.0.0.1:8000/")
    parser.add_argument("--pages", type=int, default=6)
    args = parser.parse_args()
    loads, ready = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True)  # Debian's
        for _ in range(args.pages):
            context = browser.new_context()
            page = context.new_page()
            t0 = time.perf_counter()
            page.goto(args.url, wait_until="load")
            loads.append(time.perf_counter() - t0)
            page.wait_for_function("() => window.__sketchpose !== undefined", timeout=20_000)
            ready.append(time.perf_counter() - t0)
            context.close()
        browser.close()
    ms = lambda xs: f"median {statistics.median(xs) * 1000:.0f} ms, max {max(xs) * 1000:.0f} ms"  # noqa: E731
    print(f"{args.pages} fresh pages: load event {ms(loads)}; app ready {ms(ready)}")


if __name__ == "__main__":
    main()
