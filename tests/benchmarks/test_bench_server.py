"""``POST /api/pose`` over HTTP on loopback, against ``sketchpose serve`` in its own process
(pytest-benchmark; off by default, ``make bench`` turns it on).

- one client on a persistent connection (``httpx.Client``) posting the demo request: the
  latency a dragging page sees. Two baselines in the same run: the same client against a
  server that answers at once with canned bytes of the response's size (the floor of
  httpx and loopback), and, in test_bench_api.py, ``sp.pose`` in process;
- 50 concurrent clients sending 2,000 requests: every answer a 200 with a pose, the
  percentiles written to out/server-load.json (reported, not asserted).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from support.load import percentile, post_concurrently
from support.servers import serve_canned, serve_in_process

import sketchpose as sp

ROOT = Path(__file__).resolve().parents[2]
JSON = {"content-type": "application/json"}


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    with serve_in_process() as url:
        yield url


def _demo_body(solutions: int | None = None) -> bytes:
    request = sp.demo_request().to_json()
    request["image"].pop("path", None)
    if solutions is not None:
        request["solutions"] = solutions
    return json.dumps(request).encode()


def _time_posts(benchmark, url: str, body: bytes) -> httpx.Response:
    with httpx.Client(base_url=url, timeout=30.0) as client:

        def post() -> httpx.Response:
            return client.post("/api/pose", content=body, headers=JSON)

        for _ in range(200):  # warm the connection, the server's caches and the allocator
            post()
        return benchmark.pedantic(post, rounds=3000, iterations=1)


def test_pose_over_http_one_client(benchmark, report_p95, server: str) -> None:
    r = _time_posts(benchmark, server, _demo_body())
    assert r.status_code == 200 and r.json()["solutions"]


def test_canned_answer_over_http_one_client(benchmark, report_p95, server: str) -> None:
    size = len(httpx.post(server + "api/pose", content=_demo_body(), headers=JSON).content)
    with serve_canned(size) as canned:
        r = _time_posts(benchmark, canned, _demo_body())
    assert r.status_code == 200 and len(r.content) == size


CLIENTS, REQUESTS = 50, 2000


def test_fifty_clients_two_thousand_requests(benchmark, capsys, server: str) -> None:
    if benchmark.disabled:
        pytest.skip("a load run: make bench runs it (tests/python/test_server_load.py is its small twin)")
    body = _demo_body(solutions=1)
    runs: list[tuple[float, list[float], list[str]]] = []

    def load() -> None:
        t0 = time.perf_counter()
        latencies, failures = post_concurrently(server, body, CLIENTS, REQUESTS)
        runs.append((time.perf_counter() - t0, latencies, failures))

    benchmark.pedantic(load, rounds=1, iterations=1)
    wall, latencies, failures = runs[0]
    assert failures == []
    assert len(latencies) == REQUESTS
    ms = [x * 1000 for x in latencies]
    report = {
        "clients": CLIENTS,
        "requests": REQUESTS,
        "request": "the char4 demo request (6 orient marks, 4 targets with via marks), solutions 1",
        "wall_s": round(wall, 2),
        "requests_per_s": round(REQUESTS / wall, 1),
        "latency_ms": {q: round(percentile(ms, p), 2) for q, p in (("p50", 0.5), ("p90", 0.9), ("p99", 0.99))}
        | {"max": round(max(ms), 2)},
    }
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    (out / "server-load.json").write_text(json.dumps(report, indent=1))
    with capsys.disabled():
        print(f"\nload: {report}")
