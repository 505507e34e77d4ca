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
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from support.load import percentile, post_concurrently
from support.servers import serve_canned, serve_child, serve_in_process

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


def _rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _many_joints_bvh(n: int) -> bytes:
    """A BVH of ``n`` joints in one chain, over the readers' bound: refused, after parsing."""
    lines = ["HIERARCHY", "ROOT Hips", "{", "OFFSET 0 0 0", "CHANNELS 3 Xrotation Yrotation Zrotation"]
    for k in range(1, n):
        lines += [f"JOINT j{k}", "{", "OFFSET 0 1 0", "CHANNELS 3 Xrotation Yrotation Zrotation"]
    lines += ["End Site", "{", "OFFSET 0 1 0", "}"] + ["}"] * n
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.0333", " ".join(["0"] * (3 * n))]
    return "\n".join(lines).encode()


def _slow_client(url: str, stop: threading.Event) -> None:
    """Sends a request's headers a byte every 0.2 s until ``stop`` (a slow or stalled client)."""
    host, port = url.split("//")[1].strip("/").split(":")
    with socket.create_connection((host, int(port))) as sock:
        for byte in b"POST /api/pose HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n":
            if stop.wait(0.2):
                return
            try:
                sock.send(bytes([byte]))
            except OSError:  # the server closed it: a slow client may be cut off
                return


def test_health_answers_under_load_slow_clients_and_a_big_upload(benchmark, capsys) -> None:
    """50 clients x 40 demo requests, 30 slow clients and a 10,000-joint rig uploaded at
    once; /api/health polled throughout; then 1,000 uploads against the bounded store.
    Reported to out/server-hostile-load.json; asserted: no failed pose, every health 200,
    the oldest uploads evicted."""
    if benchmark.disabled:
        pytest.skip("a load run: make bench runs it")
    rig = (ROOT / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh").read_bytes()
    with serve_child() as (url, pid):
        rss_before = _rss_mib(pid)
        stop = threading.Event()
        health: list[tuple[float, int]] = []

        def poll() -> None:
            with httpx.Client(base_url=url, timeout=30.0) as client:
                while not stop.is_set():
                    t0 = time.perf_counter()
                    status = client.get("/api/health").status_code
                    health.append((time.perf_counter() - t0, status))
                    stop.wait(0.02)

        slow = [threading.Thread(target=_slow_client, args=(url, stop)) for _ in range(30)]
        poller = threading.Thread(target=poll)
        upload: list[int] = []
        big = threading.Thread(
            target=lambda: upload.append(
                httpx.post(
                    url + "api/actors", files={"file": ("many.bvh", _many_joints_bvh(10_000))}, timeout=120
                ).status_code
            )
        )
        for t in (*slow, poller, big):
            t.start()
        runs: list[tuple[float, list[float], list[str]]] = []

        def load() -> None:
            t0 = time.perf_counter()
            latencies, failures = post_concurrently(url, _demo_body(solutions=1), 50, 2000)
            runs.append((time.perf_counter() - t0, latencies, failures))

        benchmark.pedantic(load, rounds=1, iterations=1)
        wall, latencies, failures = runs[0]
        big.join(120)
        stop.set()
        for t in (*slow, poller):
            t.join(30)
        rss_loaded = _rss_mib(pid)
        with httpx.Client(base_url=url, timeout=60.0) as client:
            keys = [
                client.post("/api/actors", files={"file": ("clip.bvh", rig)}).json()["id"]
                for _ in range(1000)
            ]
            body = json.loads(_demo_body(solutions=1))
            gone = [
                client.post("/api/pose", json={**body, "actor": k}).json().get("error", {}).get("type")
                == "UnknownActor"
                for k in (keys[0], keys[-1])
            ]
        rss_after = _rss_mib(pid)
    assert failures == [] and len(latencies) == 2000
    assert health and all(status == 200 for _, status in health)
    assert upload and 400 <= upload[0] < 500  # over the joints' bound: refused, not a 5xx
    assert gone == [True, False]
    ms = sorted(h * 1000 for h, _ in health)
    report = {
        "load": "50 clients x 40 demo requests (solutions 1), 30 slow clients, a 10,000-joint BVH uploaded",
        "wall_s": round(wall, 2),
        "requests_per_s": round(2000 / wall, 1),
        "pose_latency_ms_p50_p99": [
            round(percentile([x * 1000 for x in latencies], q), 1) for q in (0.5, 0.99)
        ],
        "health_polls": len(ms),
        "health_ms_p50_p99_max": [
            round(percentile(ms, 0.5), 1),
            round(percentile(ms, 0.99), 1),
            round(ms[-1], 1),
        ],
        "big_upload_status": upload[0],
        "rss_mib_before_loaded_after_1000_uploads": [round(rss_before), round(rss_loaded), round(rss_after)],
    }
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    (out / "server-hostile-load.json").write_text(json.dumps(report, indent=1))
    with capsys.disabled():
        print(f"\nhostile load: {report}")
