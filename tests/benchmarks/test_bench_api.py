"""The demo request end to end through the Python API (pytest-benchmark; off by default,
`make bench` turns it on). The native call alone is measured beside it as the baseline.
Each prints its 95th percentile, which pytest-benchmark's table does not show."""

from __future__ import annotations

import pytest

import sketchpose as sp
from sketchpose import _native


@pytest.fixture
def report_p95(benchmark, capsys):
    yield
    stats = benchmark.stats
    if stats is not None:  # None when benchmarks are disabled: the call ran once, untimed
        data = stats.stats.sorted_data
        p95_us = data[int(0.95 * (len(data) - 1))] * 1e6
        with capsys.disabled():
            print(f"\n{benchmark.name}: p95 {p95_us:.1f} us over {len(data)} rounds")


def test_demo_request_through_the_python_api(benchmark, report_p95):
    actor, request = sp.Actor.default(), sp.demo_request()
    result = benchmark(sp.pose, actor, request)
    assert result.solutions


def test_demo_request_native_call_only(benchmark, report_p95):
    actor, req = sp.Actor.default(), sp.demo_request()
    targets = [
        (actor.index(t.joint), *t.xy, [(actor.index(v.joint), *v.xy) for v in t.via]) for t in req.targets
    ]
    orient = [(actor.index(m.joint), *m.xy) for m in req.orient]
    image = (float(req.image.width), float(req.image.height))
    result = benchmark(_native.solve, actor.skeleton, image_size=image, orient=orient, targets=targets)
    assert result["solutions"]
