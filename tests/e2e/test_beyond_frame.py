"""Marks beyond the picture's frame: a half-body picture (the bundled drawing cut off above
its hips) has its hips marked below the frame, in the margin shown around it, and is
posed; a click beyond that margin places nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from conftest import App
from PIL import Image

import sketchpose as sp

ROOT = Path(__file__).resolve().parents[2]
DRAWING = ROOT / "python" / "sketchpose" / "data" / "char4" / "texture.png"
CUT_AT = 280
"""The half-body picture's height: the drawing's hips (y 323 to 328) lie below it."""


def test_hips_below_a_half_body_frame_are_marked_and_posed(app: App, artifacts: Path, tmp_path: Path) -> None:
    half = tmp_path / "half-body.png"
    Image.open(DRAWING).crop((0, 0, 216, CUT_AT)).save(half)
    app.page.set_input_files("#picture-file", str(half))
    app.wait(f"() => window.__sketchpose.state.session.picture.height === {CUT_AT}")
    app.idle()
    request = sp.demo_request()
    orient = {m.joint: m.xy for m in request.orient}
    assert all(y > CUT_AT for j, (_, y) in orient.items() if j in ("Hips", "LeftUpLeg", "RightUpLeg"))
    hands = {t.joint: t for t in request.targets if t.joint.endswith("Hand")}

    # Without the margin, a click below the frame places nothing.
    app.place("Hips", [92, CUT_AT + 10])
    app.idle()
    assert app.state()["session"]["marks"] == []
    corner = app.client_xy([0, 0])
    app.page.click("#beyond-frame")
    app.wait("() => document.getElementById('beyond-frame').classList.contains('on')")
    assert app.client_xy([0, 0]) != corner  # the picture moved over to make room

    for joint, xy in orient.items():
        app.place(joint, list(xy))
    for joint, t in hands.items():
        app.place(t.via[0].joint, list(t.via[0].xy))
        app.place(joint, list(t.xy))
    app.idle()
    s = app.state()
    marks = {m["joint"]: m["xy"] for m in s["session"]["marks"]}
    assert len(marks) == len(orient) + 2 * len(hands)
    for joint, xy in orient.items():
        assert np.hypot(*np.subtract(marks[joint], xy)) < 1.5, joint  # where it was clicked
    assert s["response"] is not None and s["error"] is None
    # Posed onto them: the hips drawn below the frame, near their mark.
    posed = s["posed"]
    hips = posed["pixels"][posed["names"].index("Hips")]
    assert hips[1] > CUT_AT and np.hypot(*np.subtract(hips, marks["Hips"])) < 25
    app.page.locator("#picture").screenshot(path=str(artifacts / "75-beyond-the-frame.png"))

    # With marks out there the margin stays, even when no longer asked for.
    app.page.click("#beyond-frame")
    assert app.page.evaluate("() => document.getElementById('beyond-frame').classList.contains('on')")
    # A click beyond the margin (half the picture's width past its right edge) places nothing.
    app.page.click('#joints li[data-joint="LeftFoot"]')
    app.page.mouse.click(*app.client_xy([216 * 1.5 + 12, 100]))
    app.idle()
    assert len(app.state()["session"]["marks"]) == len(marks)
    assert app.errors == []
