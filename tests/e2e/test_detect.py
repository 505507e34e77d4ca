"""Detect marks on the page: the bundled drawing marked by the server's stroke-skeleton
detector, each mark with its confidence, posed, then undone in one step; and a server
without the photo extra, whose 501 is one line naming the install command, losing nothing.
The tests of this module share one page and run in order."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path
from typing import Any

import pytest
from conftest import App

import sketchpose as sp
from sketchpose.demo import DEMO_DIR
from sketchpose.detect.model import INSTALL_HINT, MissingExtraError

DEMO = json.loads((DEMO_DIR / "request.json").read_text())


def _points(request: dict[str, Any]) -> dict[str, list[float]]:
    """Every mark of a request by joint: orient, targets and their via marks."""
    points = {m["joint"]: m["xy"] for m in request["orient"]}
    for t in request["targets"]:
        points[t["joint"]] = t["xy"]
        points.update({v["joint"]: v["xy"] for v in t.get("via", [])})
    return points


def _marks(app: App) -> dict[str, list[float]]:
    return {m["joint"]: m["xy"] for m in app.state()["session"]["marks"]}


CAMERA_OF = {"drawing": "weak-perspective", "photo": "perspective"}
"""The side panel's *Picture* choice that has the page detect each kind."""


def _detect(app: App, kind: str) -> None:
    app.idle()
    app.page.select_option("#camera-model", CAMERA_OF[kind])
    app.idle()
    app.page.click("#detect-marks")
    # The button is disabled while the server detects.
    app.wait("() => !document.getElementById('detect-marks').disabled")
    app.idle()


def test_detect_marks_on_the_demo_drawing_then_undo(app: App, artifacts: Path) -> None:
    assert _marks(app) == {}  # the page starts on the demo drawing, unmarked
    _detect(app, "drawing")
    s = app.state()
    marks = _marks(app)
    # The same marks as the detector gives in Python, every one with its confidence.
    expected = sp.detect(DEMO_DIR / "texture.png", kind="drawing").document()
    assert marks == _points(expected["request"])
    assert s["detected"]["confidence"] == expected["confidence"]
    # On the figure: against the demo's hand-placed marks, the PCK@0.2 of the torso
    # (neck to hips) for drawings, >= 80 %, and none off by half a torso.
    truth = _points(DEMO)
    torso = math.dist(truth["Neck"], truth["Hips"])
    off = {j: math.dist(xy, truth[j]) / torso for j, xy in marks.items() if j in truth}
    assert len(off) >= 12, off
    assert sum(d <= 0.2 for d in off.values()) >= 0.8 * len(off), off
    assert max(off.values()) < 0.5, off
    # Posed as usual: every target and via joint lies within its limb's reported error of
    # its mark, and the legs (which the drawing's proportions allow) reach theirs.
    assert s["posed"] is not None and s["error"] is None
    names = s["posed"]["names"]

    def off_mark(joint: str) -> float:
        return math.dist(s["posed"]["pixels"][names.index(joint)], marks[joint])

    for limb in s["response"]["limbs"]:
        sol = limb["solutions"][s["posed"]["limbs"][limb["target"]] - 1]
        for joint in [limb["target"], *(j for j in limb["chain"][1:-1] if j in marks)]:
            assert off_mark(joint) <= sol["error_px"] + 1e-6, (joint, off_mark(joint), sol["error_px"])
    assert off_mark("LeftFoot") < 3.0 and off_mark("RightFoot") < 3.0
    notice = app.page.inner_text("#notice-text")
    assert f"Detected {len(marks)} marks on 'char4.png' (drawing)" in notice, notice
    # The tooltip of a mark under the pointer says its confidence.
    hand = marks["LeftHand"]
    app.page.mouse.move(*app.client_xy(hand))
    title = app.page.get_attribute("#overlay", "title")
    share = round(expected["confidence"]["LeftHand"] * 100)
    assert title == f"left hand: detected, confidence {share} %", title
    app.shot(artifacts / "40-detected-marks.png")

    app.page.click("#undo")
    app.wait("() => window.__sketchpose.state.session.marks.length === 0")
    app.idle()
    assert app.state()["posed"] is None
    app.shot(artifacts / "41-detected-marks-undone.png")
    assert app.errors == []


def test_detected_marks_are_edited_as_any(app: App) -> None:
    app.page.click("#redo")
    app.wait("() => window.__sketchpose.state.session.marks.length > 0")
    app.idle()
    before = _marks(app)
    app.delete_mark("LeftHand")
    after = _marks(app)
    assert set(before) - set(after) == {"LeftHand"}
    assert app.state()["posed"] is not None  # the torso's marks are all there still
    app.page.keyboard.press("Control+z")
    app.wait(f"() => window.__sketchpose.state.session.marks.length === {len(before)}")
    assert _marks(app) == before


MISSING_EXTRA = {"type": "MissingExtra", "message": str(MissingExtraError()), "field": "photo"}


def _assert_nothing_lost(app: App, before: dict[str, Any]) -> None:
    app.wait("() => window.__sketchpose.state.error !== null")
    line = app.page.inner_text("#error-text")
    assert INSTALL_HINT in line and "\n" not in line, line
    after = app.state()
    assert after["session"]["marks"] == before["session"]["marks"]
    assert after["session"]["picture"]["url"] == before["session"]["picture"]["url"]
    assert after["posed"] is not None
    app.page.click("#error-close")


def test_a_photo_without_the_extra_is_one_line_naming_the_install(app: App, artifacts: Path) -> None:
    # The server as one without the photo extra answers, whatever this one has installed.
    def missing(route: Any) -> None:
        route.fulfill(status=501, content_type="application/json", body=json.dumps({"error": MISSING_EXTRA}))

    app.page.route("**/api/detect?*", missing)
    try:
        before = app.state()
        _detect(app, "photo")
        assert app.page.inner_text("#error-text") == MISSING_EXTRA["message"]
        app.shot(artifacts / "42-detect-without-the-photo-extra.png")
        _assert_nothing_lost(app, before)
    finally:
        app.page.unroute("**/api/detect?*", missing)


@pytest.mark.skipif(importlib.util.find_spec("mediapipe") is not None, reason="the photo extra is installed")
def test_this_server_without_the_extra_says_so(app: App) -> None:
    before = app.state()
    _detect(app, "photo")
    _assert_nothing_lost(app, before)
