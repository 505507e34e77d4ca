"""Concurrent clients against ``sketchpose serve`` in its own process: every answer is a
200 with a pose. The small twin of the load benchmark (tests/benchmarks/test_bench_server.py,
2,000 requests under ``make bench``); nothing here is timed."""

from __future__ import annotations

import copy
import json

from support.load import post_concurrently
from support.servers import serve_in_process


def test_ten_clients_fifty_requests(demo_json: dict) -> None:
    req = copy.deepcopy(demo_json)
    req["image"].pop("path")
    req["solutions"] = 1
    with serve_in_process() as url:
        latencies, failures = post_concurrently(url, json.dumps(req).encode(), clients=10, requests=50)
    assert failures == []
    assert len(latencies) == 50
