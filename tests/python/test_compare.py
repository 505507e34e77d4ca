"""`sketchpose compare`: the angle between two rotations against its closed form, a pose
against itself, the table's order, and bad input (exit 2, one line, nothing written)."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sketchpose.actor import Actor
from sketchpose.compare import ComparedPose, differences, read_pose, rotation_angle_deg
from sketchpose.demo import demo_request

CLIP = Path(__file__).parents[2] / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


def axis_angle(axis: list[float], angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.array([*(math.sin(angle / 2) * a), math.cos(angle / 2)])


def hamilton(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The product p q of [x, y, z, w] quaternions, written out."""
    (x1, y1, z1, w1), (x2, y2, z2, w2) = p, q
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize("angle", [0.0, 1e-7, 0.3, 1.0, math.pi / 2, 3.0, math.pi])
@pytest.mark.parametrize("axis", [[0, 0, 1], [1, 2, -3]])
def test_the_angle_of_a_known_rotation_pair_is_its_closed_form(axis, angle):
    q1 = axis_angle([0.3, -1, 0.2], 0.8)
    q2 = hamilton(q1, axis_angle(axis, angle))
    assert rotation_angle_deg(q1, q2) == pytest.approx(math.degrees(angle), abs=1e-9)
    # q and -q are one rotation; the angle never passes 180 degrees
    assert rotation_angle_deg(q1, -q2) == pytest.approx(math.degrees(angle), abs=1e-9)
    assert rotation_angle_deg(q2, q1) == pytest.approx(math.degrees(angle), abs=1e-9)


def test_two_turns_about_one_axis_differ_by_their_difference():
    a, b = axis_angle([0, 1, 0], 0.25), axis_angle([0, 1, 0], 2.0)
    assert rotation_angle_deg(a, b) == pytest.approx(math.degrees(1.75), abs=1e-9)
    # past half a turn the shorter way round is the angle: 350 degrees apart is 10
    assert rotation_angle_deg(axis_angle([0, 1, 0], 0.0), axis_angle([0, 1, 0], math.radians(350))) == (
        pytest.approx(10.0, abs=1e-9)
    )


@pytest.fixture(scope="module")
def demo(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo")
    assert run("demo", "-o", str(out), "--format", "json,bvh").returncode == 0
    return out


def test_a_pose_against_itself_and_its_bvh_differs_by_nothing(demo):
    actor = Actor.default()
    pose = read_pose(str(demo / "pose.json"), actor)
    for other in (str(demo / "pose.json"), f"{demo / 'pose.bvh'}:0"):
        rows = differences(pose, read_pose(other, actor))
        assert {r.joint for r in rows} == set(actor.names)
        # the BVH holds Euler angles written with 6 decimals
        assert max(r.angle_deg for r in rows) < 1e-3
        assert max(r.bone_deg or 0.0 for r in rows) < 1e-3


def test_one_joint_turned_shows_in_its_row_and_its_descendants_world_rows(demo, tmp_path):
    data = json.loads((demo / "pose.json").read_text())
    q = np.array(data["LeftForeArm"]["rotation"])
    data["LeftForeArm"]["rotation"] = hamilton(q, axis_angle([0, 0, 1], math.radians(30))).tolist()
    (tmp_path / "turned.json").write_text(json.dumps(data))
    r = run("compare", str(demo / "pose.json"), str(tmp_path / "turned.json"), "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    with (tmp_path / "out" / "compare.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows[0]["joint"] == "LeftForeArm"
    assert float(rows[0]["angle_deg"]) == pytest.approx(30.0, abs=1e-3)
    assert all(float(row["angle_deg"]) < 1e-3 for row in rows[1:])
    world = {row["joint"]: float(row["world_angle_deg"]) for row in rows}
    assert world["LeftHand"] == pytest.approx(30.0, abs=1e-3) and world["LeftArm"] < 1e-3
    assert (tmp_path / "out" / "compare.png").stat().st_size > 0


def test_the_table_has_a_row_per_joint_largest_first(tmp_path):
    r = run("compare", f"{CLIP}:3", f"{CLIP}:20", "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    with (tmp_path / "out" / "compare.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["joint", "angle_deg", "world_angle_deg", "bone_deg"]
    angles = [float(row["angle_deg"]) for row in rows]
    assert angles == sorted(angles, reverse=True) and angles[0] > 10
    assert {row["joint"] for row in rows} == set(Actor.load(CLIP).names)


def _session(marks: dict[str, tuple[float, float]], version: int = 1) -> dict:
    req = demo_request()
    return {
        "format": "sketchpose-session",
        "version": version,
        "picture": {
            "name": "p.png",
            "width": req.image.width,
            "height": req.image.height,
            "url": "data:image/png;base64,",
        },
        "marks": [{"joint": j, "xy": list(xy)} for j, xy in marks.items()],
        "choices": {"view": 0, "limbs": {}, "proportions": "drawing"},
        "rig": None,
    }


def _demo_marks() -> dict[str, tuple[float, float]]:
    req = demo_request()
    marks = {m.joint: tuple(m.xy) for m in req.orient}
    for t in req.targets:
        marks[t.joint] = tuple(t.xy)
        marks.update({v.joint: tuple(v.xy) for v in t.via})
    return marks


def test_a_session_is_posed_again_and_a_moved_hand_is_its_largest_row(tmp_path):
    marks = _demo_marks()
    (tmp_path / "a.json").write_text(json.dumps(_session(marks)))
    moved = dict(marks, LeftHand=(marks["LeftHand"][0] - 40, marks["LeftHand"][1] + 80))
    (tmp_path / "b.json").write_text(json.dumps(_session(moved)))
    actor = Actor.default()
    a = read_pose(str(tmp_path / "a.json"), actor)
    assert max(r.angle_deg for r in differences(a, read_pose(str(tmp_path / "a.json"), actor))) < 1e-9
    rows = differences(a, read_pose(str(tmp_path / "b.json"), actor))
    assert rows[0].joint in actor.chain("LeftHand") and rows[0].angle_deg > 5


def test_a_photo_session_is_posed_again_through_its_camera(tmp_path):
    """The page's photo camera (35 mm-equivalent focal length) is the request's pinhole of
    ``focal_px = focal_mm * diagonal / 43.27``: the session posed again is the pose of that
    request, and not the drawing's."""
    import sketchpose as sp

    marks = _demo_marks()
    photo = _session(marks)
    photo["choices"] = {
        "view": 0,
        "limbs": {},
        "proportions": "actor",
        "camera": {"model": "perspective", "focal_mm": 35},
    }
    (tmp_path / "photo.json").write_text(json.dumps(photo))
    actor = Actor.default()
    again = read_pose(str(tmp_path / "photo.json"), actor)
    req = demo_request()
    focal = 35 * math.hypot(req.image.width, req.image.height) / math.hypot(36, 24)
    camera = {"model": "perspective", "focal_px": focal}
    direct = sp.pose(actor, {**req.to_json(), "camera": camera, "proportions": "actor", "solutions": 8})
    drawn = dict(photo, choices={**photo["choices"], "camera": {"model": "weak-perspective", "focal_mm": 35}})
    (tmp_path / "drawn.json").write_text(json.dumps(drawn))
    # No limb chosen in the session: each limb's first solution, over the best body's torso.
    best = direct.solutions[0]
    rotations = [best.world_rotations[0], *best.local_rotations[1:]]  # the root's in the world
    for limb in direct.limbs:
        for joint, q in zip(limb.chain[:-1], limb.solutions[0].local_rotations, strict=True):
            rotations[actor.names.index(joint)] = q
    assert max(rotation_angle_deg(q, r) for q, r in zip(again.local_rotations, rotations, strict=True)) < 1e-6
    assert max(r.angle_deg for r in differences(again, read_pose(str(tmp_path / "drawn.json"), actor))) > 1
    bad = dict(photo, choices={**photo["choices"], "camera": {"model": "perspective", "focal_mm": 0}})
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(sp.InputError, match=r"session\.choices\.camera"):
        read_pose(str(tmp_path / "bad.json"), actor)


def _fails(tmp_path: Path, *args: str) -> str:
    out = tmp_path / "never"
    r = run("compare", *args, "-o", str(out))
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()
    return r.stderr


def test_a_reference_of_another_rig_names_the_joints_it_lacks(demo, tmp_path):
    line = _fails(tmp_path, str(demo / "pose.json"), f"{CLIP}:3")
    assert f"{CLIP}:3" in line and "another rig" in line and "lacks Spine" in line


def test_a_session_of_a_newer_version_is_refused(demo, tmp_path):
    (tmp_path / "s.json").write_text(json.dumps(_session(_demo_marks(), version=2)))
    line = _fails(tmp_path, str(demo / "pose.json"), str(tmp_path / "s.json"))
    assert "s.json: session.version: 2 is newer" in line


def test_an_unreadable_file_is_named(demo, tmp_path):
    line = _fails(tmp_path, str(demo / "pose.json"), str(tmp_path / "missing.json"))
    assert "missing.json: cannot read it" in line
    (tmp_path / "bad.json").write_text("{not json")
    assert "bad.json: not JSON" in _fails(tmp_path, str(demo / "pose.json"), str(tmp_path / "bad.json"))


def test_a_bvh_frame_out_of_range_is_refused(tmp_path):
    line = _fails(tmp_path, f"{CLIP}:0", f"{CLIP}:100000")
    assert ":100000: frame 100000 is outside the clip's" in line


def test_a_pose_file_missing_a_joint_names_it(demo, tmp_path):
    data = json.loads((demo / "pose.json").read_text())
    del data["RightHand"]
    (tmp_path / "p.json").write_text(json.dumps(data))
    assert "p.json: joints: " in _fails(tmp_path, str(demo / "pose.json"), str(tmp_path / "p.json"))


def test_compared_pose_world_rotations_compose_down_the_tree():
    actor = Actor.default()
    local = np.tile([0.0, 0.0, 0.0, 1.0], (len(actor), 1))
    local[0] = axis_angle([0, 1, 0], 0.5)
    pose = ComparedPose.of_actor("x", actor, local)
    world = pose.world_rotations()
    assert all(rotation_angle_deg(w, local[0]) < 1e-9 for w in world)


def test_the_server_sends_a_reference_for_the_page(demo):
    from fastapi.testclient import TestClient

    from sketchpose.server import create_app

    client = TestClient(create_app())
    r = client.post("/api/reference?frame=0", files={"file": ("pose.bvh", (demo / "pose.bvh").read_bytes())})
    assert r.status_code == 200, r.text
    body = r.json()
    pose = read_pose(str(demo / "pose.json"), Actor.default())
    assert body["source"] == "pose.bvh:0" and body["names"] == pose.names
    angles = [
        rotation_angle_deg(a, b) for a, b in zip(body["local_rotations"], pose.local_rotations, strict=True)
    ]
    assert max(angles) < 1e-3
    bad = client.post(
        "/api/reference?frame=5", files={"file": ("pose.bvh", (demo / "pose.bvh").read_bytes())}
    )
    assert bad.status_code == 400 and "frame 5 is outside" in bad.json()["error"]["message"]
    newer = json.dumps(_session(_demo_marks(), version=2))
    r = client.post("/api/reference", files={"file": ("s.json", newer.encode())})
    assert r.status_code == 400 and r.json()["error"]["field"] == "s.json: session.version"
