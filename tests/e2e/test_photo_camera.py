"""Photos on the page: a perspective camera with a focal length (35 mm equivalent), sent
as the request's ``camera: {model: perspective, focal_px}``, the pose drawn through it, and
kept with the session."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import App

FULL_FRAME_DIAGONAL_MM = math.hypot(36, 24)


def _demo(app: App) -> None:
    if len(app.state()["session"]["marks"]) != 14:
        app.page.click("#demo-marks")
        app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()


def _camera(app: App) -> dict:
    return app.state()["response"]["orientation"]["camera"]


def _drawn_through_camera(app: App) -> None:
    """The pose's joints are drawn where the recovered camera projects them, and each limb's
    end within its reported distance of its mark."""
    s = app.state()
    P, posed = np.array(s["response"]["orientation"]["camera"]["P"]), s["posed"]
    for xyz, pixel in zip(posed["positions"], posed["pixels"], strict=True):
        u, v, w = P @ [*xyz, 1.0]
        assert np.hypot(u / w - pixel[0], v / w - pixel[1]) < 1e-6
    marks_as = s["actor"]["marks_as"]
    mark = {marks_as[m["joint"]]: m["xy"] for m in s["session"]["marks"] if m["joint"] in marks_as}
    for limb in s["response"]["limbs"]:
        sol = limb["solutions"][posed["limbs"][limb["target"]] - 1]
        at = posed["pixels"][posed["names"].index(limb["target"])]
        assert np.hypot(*np.subtract(at, mark[limb["target"]])) <= sol["error_px"] + 1e-6


def test_a_photo_is_posed_through_a_perspective_camera_of_the_focal_chosen(app: App, artifacts: Path) -> None:
    _demo(app)
    w, h = (app.state()["session"]["picture"][k] for k in ("width", "height"))
    assert _camera(app)["model"] == "weak-perspective"
    assert app.page.is_hidden("#focal-mm")

    app.page.select_option("#camera-model", "perspective")
    app.wait("() => window.__sketchpose.state.response?.orientation.camera.model === 'perspective'")
    app.idle()
    # 50 mm by default: the angle of view of a 35 mm frame's diagonal across the picture's.
    assert _camera(app)["focal_px"] == pytest.approx(50 * math.hypot(w, h) / FULL_FRAME_DIAGONAL_MM, rel=1e-9)
    assert app.state()["session"]["choices"]["proportions"] == "actor"  # a photo's default
    P = np.array(_camera(app)["P"])
    assert P[2].tolist() == [0, 0, -1, 0]  # a pinhole: w = -Z
    _drawn_through_camera(app)

    app.page.fill("#focal-mm", "24")
    app.page.press("#focal-mm", "Enter")
    f24 = 24 * math.hypot(w, h) / FULL_FRAME_DIAGONAL_MM
    app.wait(
        f"() => Math.abs(window.__sketchpose.state.response?.orientation.camera.focal_px - {f24}) < 1e-6"
    )
    app.idle()
    _drawn_through_camera(app)
    assert app.page.inner_text("#focal-px") == f"({round(f24)} px)"
    app.shot(artifacts / "74-photo-camera-24mm.png")
    # Undo and redo step through the focal lengths.
    app.page.click("#undo")
    app.wait("() => window.__sketchpose.state.session.choices.camera.focal_mm === 50")
    app.idle()
    assert app.page.input_value("#focal-mm") == "50"
    app.page.click("#redo")
    app.wait("() => window.__sketchpose.state.session.choices.camera.focal_mm === 24")
    app.idle()

    # Kept with the session: a reload poses it through the same camera.
    app.page.wait_for_timeout(600)  # the autosave writes once changes settle
    app.page.reload()
    app.wait("() => window.__sketchpose?.state.response?.orientation.camera.model === 'perspective'")
    app.idle()
    assert app.state()["session"]["choices"]["camera"] == {"model": "perspective", "focal_mm": 24}
    assert (
        app.page.input_value("#focal-mm") == "24" and app.page.input_value("#camera-model") == "perspective"
    )

    app.page.select_option("#camera-model", "weak-perspective")
    app.wait("() => window.__sketchpose.state.response?.orientation.camera.model === 'weak-perspective'")
    assert app.state()["session"]["choices"]["proportions"] == "drawing"
    assert app.errors == []
