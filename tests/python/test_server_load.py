"""A load test on loopback: 50 concurrent clients send 2,000 pose requests to `sketchpose
serve` running in its own process. Every answer must be a 200 with a full response; the run
is bounded in count and time. The latency percentiles are printed and written to
out/server-load.json (reported, not asserted: timings depend on the machine)."""

from __future__ import annotations

import asyncio
import copy
import json
import time
from pathlib import Path

import httpx

from sketchpose.server import serve_in_process

CLIENTS = 50
REQUESTS = 2000
ROOT = Path(__file__).resolve().parents[2]


async def _run(url: str, body: bytes) -> tuple[list[float], list[str]]:
    latencies: list[float] = []
    failures: list[str] = []
    todo = iter(range(REQUESTS))
    limits = httpx.Limits(max_connections=CLIENTS)
    async with httpx.AsyncClient(base_url=url, timeout=60.0, limits=limits) as client:

        async def one_client() -> None:
            for _ in todo:
                t0 = time.perf_counter()
                r = await client.post("/api/pose", content=body, headers={"content-type": "application/json"})
                latencies.append(time.perf_counter() - t0)
                if r.status_code != 200 or len(r.json()["solutions"]) == 0:
                    failures.append(f"{r.status_code}: {r.text[:200]}")

        await asyncio.wait_for(asyncio.gather(*(one_client() for _ in range(CLIENTS))), timeout=600)
    return latencies, failures


def _percentile(sorted_values: list[float], q: float) -> float:
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]


def test_fifty_clients_two_thousand_requests(demo_json: dict) -> None:
    req = copy.deepcopy(demo_json)
    req["image"].pop("path")
    req["solutions"] = 1
    with serve_in_process() as url:
        t0 = time.perf_counter()
        latencies, failures = asyncio.run(_run(url, json.dumps(req).encode()))
        wall = time.perf_counter() - t0
    assert failures == []
    assert len(latencies) == REQUESTS
    ms = sorted(x * 1000 for x in latencies)
    report = {
        "clients": CLIENTS,
        "requests": REQUESTS,
        "request": "the char4 demo request (6 orient marks, 4 targets with via marks), solutions 1",
        "wall_s": round(wall, 2),
        "requests_per_s": round(REQUESTS / wall, 1),
        "latency_ms": {
            q: round(_percentile(ms, p), 2) for q, p in (("p50", 0.5), ("p90", 0.9), ("p99", 0.99))
        }
        | {"max": round(ms[-1], 2)},
    }
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    (out / "server-load.json").write_text(json.dumps(report, indent=1))
    print(f"\nload test: {report}")
