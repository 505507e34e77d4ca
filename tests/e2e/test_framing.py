"""The 3D view frames the character after a rig upload: the whole body as drawn (a skinned
mesh reaches past its joints: RobotExpressive's head is far above its head joint) inside
the main view and the side view, and large in it. Judged on the pixels, with the skeleton
hidden, so what shows is the body."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from conftest import App
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "testdata" / "rigs" / "RobotExpressive.glb"
BACKGROUND = np.array([0xF4, 0xF4, 0xF1])
"""The 3D view's background colour (ui/view3d.ts)."""
MINI_SHARE = 0.38
"""The mini-views' share of the 3D view's height (ui/view3d.ts)."""


def _demo(app: App) -> None:
    if len(app.state()["session"]["marks"]) != 14:
        app.page.click("#demo-marks")
        app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()


def _view_pixels(app: App, path: Path) -> np.ndarray:
    """The 3D view's canvas, skeleton hidden, as RGB ints (also saved to ``path``)."""
    app.page.keyboard.press("k")
    app.wait("() => !document.getElementById('skeleton').classList.contains('on')")
    png = app.page.locator("#view3d canvas").screenshot()
    app.page.keyboard.press("k")
    Path(path).write_bytes(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _body(region: np.ndarray) -> np.ndarray:
    """Where the body shows: coloured pixels (the robot's paint), not the grey floor grid
    (seen edge-on, a line across the side view), a divider or the background."""
    return (region.max(axis=2) - region.min(axis=2)) > 30


def test_an_uploaded_glb_is_framed_whole_and_large(app: App, artifacts: Path) -> None:
    _demo(app)
    app.page.set_input_files("#rig-file", str(ROBOT))
    app.wait("() => window.__sketchpose.state.actorId.startsWith('upload-') && window.__sketchpose.idle")
    app.wait("() => window.__sketchpose.bodyKind() === 'gltf'")
    app.idle()
    pixels = _view_pixels(app, artifacts / "70-framed-robot.png")
    h = pixels.shape[0]
    front = pixels[: h - round(h * MINI_SHARE) - 2]  # above the divider
    # Nothing cut at the main view's edges: its border rows and columns are background.
    for edge in (front[:3], front[:, :3], front[:, -3:]):
        assert np.abs(edge - BACKGROUND).max() <= 12
    rows = np.flatnonzero(_body(front).any(axis=1))
    assert rows.size and (rows[-1] - rows[0]) / front.shape[0] > 0.55, rows
    # The side view, framed at every pose, keeps the body whole too (its label, HTML over
    # the canvas, covers the top-left corner).
    side = pixels[h - round(h * MINI_SHARE) + 2 :, : pixels.shape[1] // 2 - 2]
    for edge in (side[:2, 160:], side[22:, :2], side[:, -2:]):
        assert not _body(edge).any()
    assert _body(side).any()
    assert app.errors == []
