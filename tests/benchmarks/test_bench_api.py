"""The demo request end to end through the Python API (pytest-benchmark; off by default,
`make bench` turns it on). The native call alone is measured beside it as the baseline.
Each prints its median and 95th percentile (conftest.py)."""

from __future__ import annotations

import sketchpose as sp
from sketchpose import _native


def test_demo_request_through_the_python_api(benchmark, report_p95):
    actor, request = sp.Actor.default(), sp.demo_request()
    result = benchmark(sp.pose, actor, request)
    assert result.solutions


def test_demo_request_native_call_only(benchmark, report_p95):
    actor, req = sp.Actor.default(), sp.demo_request()
    targets = [
        (actor.index(t.joint), *t.xy, [(actor.index(v.joint), *v.xy) for v in t.via], None)
        for t in req.targets
    ]
    orient = [(actor.index(m.joint), *m.xy) for m in req.orient]
    image = (float(req.image.width), float(req.image.height))
    # The same problem as the API's: the demo request's drawn proportions (the keyword's
    # default is the actor's), so that the difference is the Python around the call.
    result = benchmark(
        _native.solve,
        actor.skeleton,
        image_size=image,
        orient=orient,
        targets=targets,
        proportions=req.proportions_used(),
    )
    assert result["solutions"]
