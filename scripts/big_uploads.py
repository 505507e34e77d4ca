"""Many big rig uploads at once against ``sketchpose serve``: the statuses, the server's
peak RSS and ``/api/health``'s worst wait while they run. A measurement tool, not part of
the product (run from the repository root):

    .venv/bin/python scripts/big_uploads.py --uploads 20 --frames 225000

(225,000 frames of the tests' humanoid make a BVH of about 49 MB, under the default 50 MB
upload cap.)
"""

from __future__ import annotations

import argparse
import collections
import sys
import threading
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from support.humanoid import humanoid_bvh
from support.servers import serve_child


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--uploads", type=int, default=20)
    parser.add_argument("--frames", type=int, default=225_000)
    args = parser.parse_args()
    clip = humanoid_bvh(frames=args.frames).encode()
    print(f"clip {len(clip) / 1e6:.1f} MB, {args.uploads} uploads at once")
    with serve_child() as (url, pid):
        peak, health = [rss_mib(pid)], []
        statuses: collections.Counter[int] = collections.Counter()
        stop = threading.Event()

        def watch() -> None:
            while not stop.is_set():
                peak.append(rss_mib(pid))
                stop.wait(0.1)

        def poll() -> None:
            with httpx.Client(base_url=url, timeout=60) as client:
                while not stop.is_set():
                    t0 = time.perf_counter()
                    client.get("/api/health")
                    health.append(time.perf_counter() - t0)
                    stop.wait(0.2)

        def upload() -> None:
            r = httpx.post(url + "api/actors", files={"file": ("big.bvh", clip)}, timeout=300)
            statuses[r.status_code] += 1

        watchers = [threading.Thread(target=watch), threading.Thread(target=poll)]
        uploads = [threading.Thread(target=upload) for _ in range(args.uploads)]
        t0 = time.perf_counter()
        for t in (*watchers, *uploads):
            t.start()
        for t in uploads:
            t.join()
        stop.set()
        for t in watchers:
            t.join()
        print(
            f"done in {time.perf_counter() - t0:.1f} s: statuses {dict(statuses)}; server RSS "
            f"{peak[0]:.0f} MiB before, {max(peak):.0f} MiB at the peak; /api/health worst "
            f"{max(health) * 1000:.0f} ms "
            f"over {len(health)} polls"
        )


if __name__ == "__main__":
    main()
