"""Any rig, mapped: a rig's joints assigned to the body's roles by clicking them in the 3D
view (the roles still to assign listed, the selected one highlighted, undo, Done), the map
saved with the session, reused, and downloaded for ``--roles``; a rig whose roles are not
found opens the step by itself, and a map that does not fit is one line, with nothing on
the page lost."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import App
from support.humanoid import HUMANOID, SEATED, humanoid_bvh, unnamed

from sketchpose.rigs import read_rig
from sketchpose.rigs.roles import assign_roles

ROOT = Path(__file__).resolve().parents[2]
CESIUM = ROOT.parent / "shared" / "data" / "gltf" / "CesiumMan.glb"
REQUIRED = [
    "pelvis",
    "chest",
    "head",
    *(f"{s}_{p}" for s in "lr" for p in ("shoulder", "elbow", "wrist")),
    *(f"{s}_{p}" for s in "lr" for p in ("hip", "knee", "ankle")),
]
"""The roles the page asks for, in its list's order (web/src/mapping.ts)."""


def _demo(app: App) -> None:
    if len(app.state()["session"]["marks"]) != 14:
        app.page.click("#demo-marks")
        app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()


def _step(app: App) -> dict[str, Any] | None:
    return app.js("() => window.__sketchpose.mapping()")


def _marks_met(app: App) -> list[float]:
    """Each limb's distance from its mark (px), after checking that its target joint lies
    within that distance of its mark on the page's own projection."""
    s = app.state()
    posed, marks_as = s["posed"], s["actor"]["marks_as"]
    mark = {marks_as[m["joint"]]: m["xy"] for m in s["session"]["marks"] if m["joint"] in marks_as}
    errors = []
    for limb in s["response"]["limbs"]:
        sol = limb["solutions"][posed["limbs"][limb["target"]] - 1]
        d = float(
            np.hypot(
                *np.subtract(posed["pixels"][posed["names"].index(limb["target"])], mark[limb["target"]])
            )
        )
        assert d <= sol["error_px"] + 1e-6, (limb["target"], d, sol["error_px"])
        errors.append(sol["error_px"])
    return errors


@pytest.mark.skipif(not CESIUM.is_file(), reason="shared/data's CesiumMan.glb is absent")
def test_cesium_man_mapped_by_hand_then_posed(app: App, artifacts: Path, tmp_path: Path) -> None:
    _demo(app)
    app.page.set_input_files("#rig-file", str(CESIUM))
    app.wait("() => window.__sketchpose.state.actorId.startsWith('upload-') && window.__sketchpose.idle")
    first_id = app.state()["actorId"]
    automatic = _marks_met(app)
    # Its joints are unnamed: the rules find them by the skeleton's shape (the truth the
    # clicks below follow; tests/python/test_rigs_wild.py checks it against the geometry).
    rig = read_rig(CESIUM)
    found = assign_roles(rig.names, rig.parents, positions=rig.rest_positions()[: len(rig)])
    joint_of = {role: rig.names[j] for j, role in found.items()}

    app.page.click("#map-joints")
    app.wait("() => window.__sketchpose.mapping() !== null")
    assert set(_step(app)["map"].values()) >= set(REQUIRED)  # started from what was found
    app.page.click("#mapping-clear")
    step = _step(app)
    assert step["map"] == {} and step["selected"] == "pelvis" and step["toAssign"] == REQUIRED
    assert app.page.is_disabled("#mapping-done")
    assert "selected" in app.page.get_attribute('#mapping-roles li[data-role="pelvis"]', "class")

    # Real clicks on the joints' spheres in the 3D view, each taking the selected role.
    for role in REQUIRED:
        assert _step(app)["selected"] == role
        x, y = app.js(f"() => window.__sketchpose.jointInView('{joint_of[role]}')")
        app.page.mouse.click(x, y)
        assert _step(app)["map"].get(joint_of[role]) == role, role
        if role == "r_shoulder":
            app.page.locator("#panel").screenshot(path=str(artifacts / "60-mapping-cesium-half-way.png"))
    # Undo takes the last assignment back and selects its role again.
    app.page.click("#mapping-undo")
    assert _step(app)["selected"] == "r_ankle" and "r_ankle" in _step(app)["toAssign"]
    x, y = app.js(f"() => window.__sketchpose.jointInView('{joint_of['r_ankle']}')")
    app.page.mouse.click(x, y)
    step = _step(app)
    assert step["toAssign"] == [] and step["map"] == {joint_of[r]: r for r in REQUIRED}
    assert app.page.is_enabled("#mapping-done")
    with app.page.expect_download() as info:
        app.page.click("#mapping-download")
    info.value.save_as(tmp_path / "cesium.roles.json")
    assert json.loads((tmp_path / "cesium.roles.json").read_text()) == step["map"]

    app.page.click("#mapping-done")
    app.wait(f"() => window.__sketchpose.state.actorId !== '{first_id}' && window.__sketchpose.idle")
    assert _step(app) is None
    s = app.state()
    assert s["session"]["rig"]["roles"] == step["map"]
    assert len(s["session"]["marks"]) == 14
    # The same roles as the rules found: the same pose, every limb as near its mark.
    errors = _marks_met(app)
    assert errors == pytest.approx(automatic, abs=0.5)
    app.wait("() => window.__sketchpose.bodyKind() === 'gltf'")
    app.shot(artifacts / "61-mapping-cesium-posed.png")

    # The map is saved with the session and reused: a reload poses the rig with it.
    app.page.wait_for_timeout(600)  # the autosave writes once changes settle
    app.page.reload()
    app.wait("() => window.__sketchpose && window.__sketchpose.state.actorId.startsWith('upload-')")
    app.idle()
    assert app.state()["session"]["rig"]["roles"] == step["map"]
    assert app.page.inner_text("#rig-roles-note").startswith("Its joints were mapped by hand")
    assert app.errors == []


def test_a_rig_without_roles_opens_the_mapping_and_a_bad_map_loses_nothing(
    app: App, artifacts: Path, tmp_path: Path
) -> None:
    _demo(app)
    if app.page.is_enabled("#default-actor"):
        app.page.click("#default-actor")
    app.wait("() => window.__sketchpose.state.actorId === 'default' && window.__sketchpose.idle")
    seated, renamed = unnamed(SEATED)
    rig = tmp_path / "seated.bvh"
    rig.write_text(humanoid_bvh(joints=seated))
    before = app.state()
    app.page.set_input_files("#rig-file", str(rig))
    app.wait("() => window.__sketchpose.mapping() !== null")
    step = _step(app)
    assert "no joint for the roles" in step["why"] and "pelvis" in step["toAssign"]
    assert app.page.is_visible("#mapping-why") and app.page.is_hidden("#error")
    # Nothing changed yet: the default actor still poses the same marks.
    s = app.state()
    assert s["actorId"] == "default" and s["session"]["marks"] == before["session"]["marks"]
    app.page.locator("#panel").screenshot(path=str(artifacts / "62-mapping-opened-by-itself.png"))

    # A map file naming a joint the rig lacks: one line, the step and the page as they were.
    bad = tmp_path / "bad.roles.json"
    bad.write_text(json.dumps({"Hips": "pelvis"}))
    app.page.set_input_files("#map-file", str(bad))
    app.wait("() => !document.getElementById('error').hidden")
    text = app.page.inner_text("#error-text")
    assert text.startswith("roles: unknown joint 'Hips'") and "\n" not in text, text
    assert _step(app) == step and app.state()["actorId"] == "default"
    assert app.state()["session"]["marks"] == before["session"]["marks"]
    bad.write_text(json.dumps({renamed["Hips"]: "tailbone"}))
    app.page.set_input_files("#map-file", str(bad))
    app.wait("() => document.getElementById('error-text').textContent.includes('tailbone')")
    assert "unknown role 'tailbone'" in app.page.inner_text("#error-text")
    assert _step(app) == step

    # Assigned (by the probe, as clicks would), Done poses it.
    bone = {
        "pelvis": "Hips", "chest": "Chest", "head": "Head",
        **{f"{s[0].lower()}_{r}": f"{s}{b}" for s in ("Left", "Right")
           for r, b in (("shoulder", "Arm"), ("elbow", "ForeArm"), ("wrist", "Hand"),
                        ("hip", "UpLeg"), ("knee", "Leg"), ("ankle", "Foot"))},
    }  # fmt: skip
    assert set(bone.values()) <= set(HUMANOID)
    for role in _step(app)["toAssign"]:
        app.js("(r) => document.querySelector(`#mapping-roles li[data-role='${r}']`).click()", role)
        app.js(f"() => window.__sketchpose.assignJoint('{renamed[bone[role]]}')")
    app.page.click("#mapping-done")
    app.wait("() => window.__sketchpose.state.actorId.startsWith('upload-') && window.__sketchpose.idle")
    s = app.state()
    assert s["actor"]["marks_as"]["LeftHand"] == renamed["LeftHand"]
    assert s["session"]["marks"] == before["session"]["marks"]
    _marks_met(app)
    app.shot(artifacts / "63-mapping-seated-posed.png")
    # The refused uploads are logged by the browser; nothing else went wrong.
    assert [e for e in app.errors if "status of 400" not in e] == []
