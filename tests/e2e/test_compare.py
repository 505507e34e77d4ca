"""A reference pose compared with the one shown: drawn over the picture and in 3D, the
per-joint angles listed largest first; a bad reference is one line and nothing is lost."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import App

CLIP = Path(__file__).parents[2] / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


def _session_file(app: App, path: Path, move: dict[str, list[float]], version: int = 1) -> Path:
    s = app.state()["session"]
    marks = [{"joint": m["joint"], "xy": move.get(m["joint"], m["xy"])} for m in s["marks"]]
    path.write_text(json.dumps({"format": "sketchpose-session", "version": version, **s, "marks": marks}))
    return path


def _rows(app: App) -> list[tuple[str, float, bool]]:
    return app.js(
        """() => [...document.querySelectorAll('#compare-rows tr')].map(r =>
            [r.dataset.joint, Number(r.cells[1].textContent), r.classList.contains('largest')])"""
    )


def test_a_reference_session_is_overlaid_and_its_angles_listed(
    app: App, tmp_path: Path, artifacts: Path
) -> None:
    app.page.click("#demo-marks")
    app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()
    hand = {m["joint"]: m["xy"] for m in app.state()["session"]["marks"]}["LeftHand"]
    ref = _session_file(app, tmp_path / "reference.json", {"LeftHand": [hand[0] - 40, hand[1] + 80]})
    app.page.set_input_files("#reference-file", str(ref))
    app.wait("() => window.__sketchpose.state.session.reference !== null")
    app.wait("() => document.querySelectorAll('#compare-rows tr').length > 0")
    rows = _rows(app)
    angles = [a for _, a, _ in rows]
    assert angles == sorted(angles, reverse=True)
    assert [largest for *_, largest in rows] == [True] + [False] * (len(rows) - 1)
    # only the left arm was moved: its chain holds the largest angle, the other limbs none
    assert rows[0][0] in {"LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"} and rows[0][1] > 5
    assert dict((j, a) for j, a, _ in rows)["RightForeArm"] == 0
    assert "reference.json" in app.page.inner_text("#reference-source")
    app.page.locator("#picture").screenshot(path=str(artifacts / "compare-picture.png"))
    app.page.screenshot(path=str(artifacts / "compare-page.png"), full_page=True)
    app.page.locator("#compare").scroll_into_view_if_needed()
    app.page.locator("#compare").screenshot(path=str(artifacts / "compare-table.png"))

    # A reference of another rig, or from a newer sketchpose: one line, the comparison kept.
    app.page.fill("#reference-frame", "3")
    app.page.set_input_files("#reference-file", str(CLIP))
    app.wait("() => !document.getElementById('error').hidden")
    assert "reference: cmu_jumping_jacks_excerpt_30fps.bvh:3: a pose of another rig" in app.page.inner_text(
        "#error-text"
    )
    newer = _session_file(app, tmp_path / "newer.json", {}, version=2)
    app.page.set_input_files("#reference-file", str(newer))
    app.wait("() => document.getElementById('error-text').textContent.includes('session.version')")
    assert "newer.json: session.version: 2 is newer" in app.page.inner_text("#error-text")
    assert len(app.state()["session"]["marks"]) == 14
    assert _rows(app) == rows and app.state()["session"]["reference"]["source"] == "reference.json"
    # the browser logs each refused upload (HTTP 400); nothing else went wrong
    assert [e for e in app.errors if "status of 400" not in e] == []


def test_the_reference_is_autosaved_and_restored_on_reload(app: App, tmp_path: Path, artifacts: Path) -> None:
    app.page.click("#demo-marks")
    app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()
    hand = {m["joint"]: m["xy"] for m in app.state()["session"]["marks"]}["RightHand"]
    ref = _session_file(app, tmp_path / "kept.json", {"RightHand": [hand[0] + 30, hand[1] - 60]})
    app.page.set_input_files("#reference-file", str(ref))
    app.wait("() => window.__sketchpose.state.session.reference?.source === 'kept.json'")
    app.wait("() => document.querySelectorAll('#compare-rows tr').length > 0")
    rows = _rows(app)
    assert rows[0][0] in {"RightShoulder", "RightArm", "RightForeArm", "RightHand"} and rows[0][1] > 5
    app.page.wait_for_timeout(600)  # the autosave writes once changes settle
    app.page.reload()
    app.wait("() => window.__sketchpose && window.__sketchpose.state.session.marks.length === 14")
    app.idle()
    app.wait("() => document.querySelectorAll('#compare-rows tr').length > 0")
    # The same comparison, drawn again: the same rows, the reference named and overlaid.
    assert _rows(app) == rows
    assert "kept.json" in app.page.inner_text("#reference-source")
    app.page.screenshot(path=str(artifacts / "73-compare-after-reload.png"))
    # Clearing it is undoable, and autosaved too.
    app.page.click("#clear-reference")
    assert app.state()["session"]["reference"] is None and app.page.is_hidden("#compare")
    app.page.click("#undo")
    app.wait("() => window.__sketchpose.state.session.reference?.source === 'kept.json'")
    # The first test's refused uploads are logged (HTTP 400); nothing else went wrong.
    assert [e for e in app.errors if "status of 400" not in e] == []
