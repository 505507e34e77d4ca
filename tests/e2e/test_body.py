"""The character, seen: the 3D view shows the body posed (the mannequin for the default
actor, an uploaded GLB's own mesh), with each joint's node on the solver's joint, and B lays
the same body over the picture through the recovered camera."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import App
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
BACKGROUND = np.array([0xF4, 0xF4, 0xF1])
"""The 3D view's background colour (ui/view3d.ts)."""
RIGS = [
    ROOT / "testdata" / "rigs" / "RobotExpressive.glb",
    ROOT.parent / "shared" / "data" / "gltf" / "CesiumMan.glb",
]


def _demo(app: App) -> None:
    if len(app.state()["session"]["marks"]) != 14:
        app.page.click("#demo-marks")
        app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()


def _worst_joint_miss(app: App) -> float:
    """How far the body's node for each joint is from the pose's joint (metres), at most."""
    pairs = app.js(
        "() => { const s = window.__sketchpose; const p = s.state.posed;"
        " return p.names.map((n, i) => [p.positions[i], s.bodyJoint(n)]); }"
    )
    return max(float(np.linalg.norm(np.subtract(a, b))) for a, b in pairs)


def _screen(app: App) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(app.page.screenshot())).convert("RGB")).astype(int)


def _body_in_view(app: App, joints: list[str]) -> list[bool]:
    """Whether the 3D view shows something other than its background at each joint, with the
    skeleton hidden (what shows there is the body)."""
    app.page.keyboard.press("k")
    app.wait("() => !document.getElementById('skeleton').classList.contains('on')")
    pixels = _screen(app)
    app.page.keyboard.press("k")
    shown = []
    for joint in joints:
        x, y = app.js(f"() => window.__sketchpose.jointInView('{joint}')")
        patch = pixels[int(y) - 1 : int(y) + 2, int(x) - 1 : int(x) + 2].reshape(-1, 3)
        shown.append(bool(np.abs(patch - BACKGROUND).max(axis=1).min() > 12))
    return shown


def test_the_default_mannequin_is_posed_in_the_3d_view(app: App, artifacts: Path) -> None:
    _demo(app)
    assert app.js("() => window.__sketchpose.bodyKind()") == "mannequin"
    assert _worst_joint_miss(app) < 1e-6
    assert _body_in_view(app, ["Spine1", "LeftForeArm", "RightLeg", "Head"]) == [True] * 4
    app.page.locator("#view3d").screenshot(path=str(artifacts / "40-mannequin-3d.png"))
    assert app.errors == []


def _alpha(app: App, points: list[tuple[float, float]]) -> list[int]:
    """The body overlay's opacity at page points (its drawing buffer is kept)."""
    return app.js(
        """(pts) => {
          const c = document.getElementById('body-overlay');
          const r = c.getBoundingClientRect();
          const t = document.createElement('canvas');
          [t.width, t.height] = [c.width, c.height];
          const g = t.getContext('2d');
          g.drawImage(c, 0, 0);
          const k = c.width / r.width;
          const at = ([x, y]) => [Math.round((x - r.left) * k), Math.round((y - r.top) * k)];
          return pts.map((p) => g.getImageData(...at(p), 1, 1).data[3]);
        }""",
        points,
    )


def test_the_body_over_the_picture_toggles(app: App, artifacts: Path) -> None:
    _demo(app)
    assert app.page.locator("#body-overlay").is_hidden()
    app.page.keyboard.press("b")
    app.wait("() => !document.getElementById('body-overlay').hidden")
    s = app.state()
    posed = s["posed"]
    # On the projected chest, hips and a forearm's middle, the body; in the picture's corner, nothing.
    at = {n: posed["pixels"][posed["names"].index(n)] for n in ("Spine1", "Hips", "LeftForeArm", "LeftHand")}
    forearm = list(np.mean([at["LeftForeArm"], at["LeftHand"]], axis=0))
    inside = [app.client_xy(xy) for xy in (at["Spine1"], at["Hips"], forearm)]
    corner = app.client_xy([2.0, 2.0])
    alphas = _alpha(app, [*inside, corner])
    assert min(alphas[:3]) > 200 and alphas[3] == 0, alphas
    # Clicks pass through it: a mark is still placed where the picture is clicked.
    assert app.page.locator("#body-overlay").evaluate("e => getComputedStyle(e).pointerEvents") == "none"
    assert app.page.locator("#body-on-picture").get_attribute("class") == "on"
    app.shot(artifacts / "41-body-on-picture.png")
    app.page.click("#body-on-picture")
    app.wait("() => document.getElementById('body-overlay').hidden")
    assert app.errors == []


@pytest.mark.parametrize("rig", RIGS, ids=[r.stem for r in RIGS])
def test_an_uploaded_glbs_own_mesh_is_posed(app: App, artifacts: Path, rig: Path) -> None:
    if not rig.is_file():
        pytest.skip(f"{rig} is absent (the shared rigs are not on this machine)")
    _demo(app)
    before = app.state()["solves"]
    app.page.set_input_files("#rig-file", str(rig))
    app.wait(f"() => window.__sketchpose.state.solves > {before} && window.__sketchpose.idle")
    app.wait("() => window.__sketchpose.bodyKind() === 'gltf'")
    assert _worst_joint_miss(app) < 1e-5
    app.page.locator("#view3d").screenshot(path=str(artifacts / f"42-glb-{rig.stem}-3d.png"))
    # The same scene's body over the picture: the file's mesh covers its own chest, hips and
    # upper arm (CesiumMan's pale grey is too near the 3D view's background to tell there).
    app.page.keyboard.press("b")
    app.wait("() => !document.getElementById('body-overlay').hidden")
    s: dict[str, Any] = app.state()
    posed, marks_as = s["posed"], s["actor"]["marks_as"]
    at = {
        b: posed["pixels"][posed["names"].index(marks_as[b])]
        for b in ("Spine1", "Hips", "LeftArm", "LeftForeArm")
    }
    upper_arm = list(np.mean([at["LeftArm"], at["LeftForeArm"]], axis=0))
    alphas = _alpha(app, [app.client_xy(xy) for xy in (at["Spine1"], at["Hips"], upper_arm)])
    assert min(alphas) > 200, alphas
    app.shot(artifacts / f"43-glb-{rig.stem}-on-picture.png")
    app.page.keyboard.press("b")
    app.page.click("#default-actor")
    app.wait("() => window.__sketchpose.bodyKind() === 'mannequin' && window.__sketchpose.idle")
    assert app.errors == []
