"""Foot contact (``sketchpose video --foot-contact``): a foot whose mark stays put is
planted inside the leg's limits, a moving foot is left alone, bad options exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sketchpose import Actor, _native
from sketchpose.sequence import SequenceOptions, parse_marks, solve_sequence
from sketchpose.sequence.contact import FootContact, contact_intervals

FRAMES = 30
LEFT_LEG = ("LeftUpLeg", "LeftLeg", "LeftFoot")
RIGHT_LEG = ("RightUpLeg", "RightLeg", "RightFoot")
ORIENT = ("Hips", "Spine1", "Neck", "LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg")
TARGETS = (
    ("Head", ()),
    ("LeftHand", ("LeftForeArm",)),
    ("RightHand", ("RightForeArm",)),
    ("LeftFoot", ("LeftLeg",)),
    ("RightFoot", ("RightLeg",)),
)


def _turn(actor: Actor, local: np.ndarray, joint: str, rotvec: list[float]) -> None:
    i = actor.index(joint)
    local[i] = (Rotation.from_rotvec(rotvec) * Rotation.from_quat(local[i])).as_quat()


def _lines(still_left: bool) -> list[str]:
    """Marks (weak perspective, 300 px/m) of the default actor raising its arm and
    swinging its right leg forwards, the pelvis in place; the left leg, slightly bent,
    stands still unless ``still_left`` is False, when it swings too."""
    actor = Actor.default()
    rest = np.array([j["rest_rotation"] for j in actor.joints], dtype=np.float64)
    lines = []
    for t in range(FRAMES):
        phase = 2.0 * t / (FRAMES - 1) - 1.0  # -1 to 1 at a steady speed: never still
        local = rest.copy()
        _turn(actor, local, "LeftLeg", [0.35, 0.0, 0.0])
        _turn(actor, local, "LeftArm", [0.0, 0.0, 0.6 + 0.5 * phase])
        _turn(actor, local, "RightForeArm", [0.8 * phase, 0.0, 0.0])
        _turn(actor, local, "RightUpLeg", [0.0, 0.0, -0.5 - 0.5 * phase])
        _turn(actor, local, "RightLeg", [0.4 + 0.3 * phase, 0.0, 0.0])
        if not still_left:
            _turn(actor, local, "LeftUpLeg", [0.0, 0.0, 0.5 + 0.5 * phase])
        local = np.asarray(_native.project_limits(actor.skeleton, local))
        positions, _ = actor.forward(local, None, None)
        xy = {
            n: [500.0 + 300.0 * p[0], 900.0 - 300.0 * p[1]]
            for n, p in zip(actor.names, positions, strict=True)
        }
        body = {
            "orient": [{"joint": j, "xy": xy[j]} for j in ORIENT],
            "targets": [
                {"joint": j, "xy": xy[j], "via": [{"joint": v, "xy": xy[v]} for v in via]}
                for j, via in TARGETS
            ],
        }
        if t == 0:
            body = {
                "version": 1,
                "actor": "default",
                "image": {"width": 1000, "height": 1000},
                "camera": {"model": "weak-perspective"},
                **body,
            }
        lines.append(json.dumps(body))
    return lines


def _solve(still_left: bool, feet: FootContact | None):
    return solve_sequence(
        Actor.default(), parse_marks(_lines(still_left)), SequenceOptions(foot_contact=feet)
    )


def _inside_limits(actor: Actor, local: np.ndarray, joints: list[int]) -> bool:
    projected = np.asarray(_native.project_limits(actor.skeleton, local))[joints]
    return bool(np.all(np.abs(np.abs(np.sum(projected * local[joints], axis=-1)) - 1.0) < 1e-9))


@pytest.mark.parametrize("root_depth", [True, False])
def test_a_still_foot_is_planted_inside_its_limits(root_depth: bool) -> None:
    feet = FootContact(root_depth=root_depth)
    planted, plain = _solve(True, feet), _solve(True, None)
    actor = planted.actor
    left = [c for c in planted.contacts if c.side == "l"]
    # the left ankle's mark never moves: one interval over the whole clip; the right's does
    assert [(c.start, c.end) for c in left] == [(0, FRAMES - 1)]
    assert not [c for c in planted.contacts if c.side == "r"]
    ankle = np.array([f.positions[actor.index("LeftFoot")] for f in planted.frames])
    assert np.abs(ankle - ankle.mean(axis=0)).max() < 1e-6
    assert np.allclose(ankle[0], left[0].position, atol=1e-6)
    leg = [actor.index(n) for n in LEFT_LEG]
    untouched = [i for i in range(len(actor)) if i not in leg]
    for f, g in zip(planted.frames, plain.frames, strict=True):
        assert _inside_limits(actor, f.local_rotations, leg)
        # the rest of the body is as posed without contact: the pelvis too
        assert np.array_equal(f.local_rotations[untouched], g.local_rotations[untouched])
        if not root_depth:
            assert np.array_equal(f.positions[0], g.positions[0])
        else:  # only the root's depth, which no mark shows, may follow the foot
            assert np.allclose(f.positions[0][:2], g.positions[0][:2], atol=1e-12)
    # the legs still meet their marks: the planted ankle projects onto its still mark
    before, after = planted.contact_px
    assert after <= before + 1.0


def test_a_moving_foot_is_left_alone() -> None:
    planted, plain = _solve(False, FootContact()), _solve(False, None)
    assert not [c for c in planted.contacts if c.side == "l"]
    actor = planted.actor
    for name in LEFT_LEG + RIGHT_LEG:
        i = actor.index(name)
        for f, g in zip(planted.frames, plain.frames, strict=True):
            assert np.array_equal(f.local_rotations[i], g.local_rotations[i])


def test_intervals_are_runs_of_still_frames_long_enough() -> None:
    # still for frames 2..5 (4 frames) and 10..16 (7 frames); 10 px steps elsewhere
    x = np.zeros(20)
    for t in range(1, 20):
        x[t] = x[t - 1] + (0.0 if (3 <= t <= 5 or 11 <= t <= 16) else 10.0)
    track = np.stack([x, np.zeros(20)], axis=1)
    assert contact_intervals(track, 1.0, 5) == [(10, 16)]
    assert contact_intervals(track, 1.0, 4) == [(2, 5), (10, 16)]
    assert contact_intervals(track, 11.0, 5) == [(0, 19)]


def test_the_cli_defaults_are_the_library_s() -> None:
    from sketchpose import cli

    d = FootContact()
    assert {"speed": d.speed, "frames": d.frames, "blend": d.blend} == cli.VIDEO_FOOT
    assert SequenceOptions().foot_contact is None  # off by default


@pytest.mark.parametrize(
    ("option", "value", "named"),
    [("--foot-speed", "0", "--foot-speed"), ("--foot-speed", "nan", "--foot-speed"),
     ("--foot-frames", "1", "--foot-frames"), ("--foot-blend", "-1", "--foot-blend")],
)  # fmt: skip
def test_bad_foot_options_exit_2_with_one_line(tmp_path: Path, option: str, value: str, named: str) -> None:
    marks = tmp_path / "marks.jsonl"
    marks.write_text("\n".join(_lines(True)[:4]) + "\n")
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpose",
            "video",
            str(marks),
            "-o",
            "out",
            "--foot-contact",
            option,
            value,
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sketchpose: error: {named}: "), run.stderr
    assert not (tmp_path / "out").exists()


def test_the_video_command_plants_feet(tmp_path: Path) -> None:
    marks = tmp_path / "marks.jsonl"
    marks.write_text("\n".join(_lines(True)) + "\n")
    cmd = [sys.executable, "-m", "sketchpose", "video", str(marks), "-o", "out", "-q", "--foot-contact"]
    run = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "foot contact: " in run.stdout and (tmp_path / "out" / "animation.bvh").is_file()
