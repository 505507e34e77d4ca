"""The mapping view: a rig's joints named beside them (so that joints can be told apart),
the one pointed at named too, and a Z-up rig standing up, as its actor does."""

from __future__ import annotations

from pathlib import Path

from conftest import App
from support.humanoid import HUMANOID, humanoid_bvh, z_up


def _demo(app: App) -> None:
    if len(app.state()["session"]["marks"]) != 14:
        app.page.click("#demo-marks")
        app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()


def _labels(app: App) -> dict[str, list[float]]:
    """Each joint label shown, by its joint and text: its box (page px)."""
    return app.js(
        "() => Object.fromEntries([...document.querySelectorAll('#view3d .joint-label')].map((e) => {"
        " const r = e.getBoundingClientRect(); return [e.dataset.joint + '|' + e.textContent,"
        " [r.left, r.top, r.right, r.bottom]]; }))"
    )


def test_a_z_up_rig_stands_with_its_joints_named(app: App, artifacts: Path, tmp_path: Path) -> None:
    _demo(app)
    rig = tmp_path / "z_up.bvh"
    rig.write_text(humanoid_bvh(joints=z_up(HUMANOID)))
    app.page.set_input_files("#rig-file", str(rig))
    app.wait("() => window.__sketchpose.state.session.rig?.name === 'z_up.bvh' && window.__sketchpose.idle")
    app.page.click("#map-joints")
    app.wait("() => window.__sketchpose.mapping() !== null")
    app.page.wait_for_timeout(200)

    def at(joint: str) -> tuple[float, float]:
        x, y = app.js(f"() => window.__sketchpose.jointInView('{joint}')")
        return x, y

    # Standing: the head well above the hips and the feet well below (the rig is 1.7 m tall
    # in the view; lying, all three were on one height).
    (_, head), (_, hips), (_, foot) = at("Head"), at("Hips"), at("LeftFoot")
    assert hips - head > 60 and foot - hips > 60, (head, hips, foot)
    # Facing the camera as the picture shows the actor: its left hand on the screen's right.
    assert at("LeftHand")[0] > at("RightHand")[0]

    app.page.locator("#view3d").screenshot(path=str(artifacts / "71-mapping-z-up-named.png"))
    labels = _labels(app)
    named = {key.split("|")[0] for key in labels}
    # Each label is its joint's name, beside its joint (its box within a few px of it).
    for key, (left, top, right, bottom) in labels.items():
        joint, text = key.split("|")
        assert joint == text and joint in HUMANOID
        x, y = at(joint)
        gap = max(left - x, x - right, top - y, y - bottom)
        assert 0 <= gap <= 10, (joint, (left, top, right, bottom), (x, y))
    # Every joint here has a role (found by name): all but a few where they crowd (the
    # neck, the shoulders) are named; no two labels overlap.
    assert {"Hips", "Head", "LeftHand", "RightHand", "LeftFoot", "RightFoot"} <= named
    assert len(named) >= len(HUMANOID) - 3
    boxes = list(labels.values())
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1], (a, b)

    # The joint pointed at is named, and stands out: one left unnamed where they crowd too.
    pointed = next((j for j in HUMANOID if j not in named), "Spine")
    x, y = at(pointed)
    app.page.mouse.move(x, y)
    app.wait(f"() => document.querySelector('#view3d .joint-label.on[data-joint=\"{pointed}\"]') !== null")
    app.page.locator("#view3d").screenshot(path=str(artifacts / "72-mapping-pointed-named.png"))
    app.page.click("#mapping-cancel")
    app.wait("() => window.__sketchpose.mapping() === null")
    assert app.js("() => document.querySelectorAll('#view3d .joint-label').length") == 0
    assert app.errors == []
