"""Sequences (``sketchpose video``): the dynamic programme, the filters, the marks file,
the animation written, and bad input."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from scipy.spatial.transform import Rotation
from support.sequence_clip import clip_marks, default_marks, score, write_marks

from sketchpose import Actor, pose
from sketchpose.errors import InputError
from sketchpose.response import PoseResponse
from sketchpose.rigs.bvh import read_bvh
from sketchpose.rigs.export import Posed, _rig_pose, actor_bvh_frame
from sketchpose.sequence import (
    OneEuro,
    SequenceOptions,
    one_euro,
    parse_marks,
    smooth_quaternions,
    solve_sequence,
    viterbi,
)
from sketchpose.sequence.outputs import DEFAULT_OUTPUTS, _rig_tracks
from sketchpose.sequence.temporal import frame_by_frame

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )


# --- the dynamic programme -------------------------------------------------------------


@pytest.mark.parametrize("seed", range(20))
def test_viterbi_finds_the_cheapest_path_of_all(seed: int) -> None:
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 4, size=rng.integers(1, 6))
    unary = [rng.uniform(0, 3, n) for n in sizes]
    pair = [None, *(rng.uniform(0, 3, (a, b)) for a, b in itertools.pairwise(sizes))]

    def total(path: tuple[int, ...]) -> float:
        return sum(unary[t][c] for t, c in enumerate(path)) + sum(
            pair[t][path[t - 1], path[t]] for t in range(1, len(path))
        )

    best = min(itertools.product(*(range(n) for n in sizes)), key=total)
    # the programme's dense form: missing choices cost inf, their pairs anything finite
    k = int(sizes.max())
    dense_unary = np.full((len(sizes), k), np.inf)
    dense_pair = rng.uniform(0, 3, (len(sizes) - 1, k, k))
    for t, n in enumerate(sizes):
        dense_unary[t, :n] = unary[t]
        if t:
            dense_pair[t - 1, : sizes[t - 1], :n] = pair[t]
    path, cost = viterbi(dense_unary, dense_pair)
    assert cost == pytest.approx(total(best))
    assert total(tuple(path)) == pytest.approx(cost)


def test_viterbi_finds_the_hand_computed_optimum() -> None:
    # Three frames, two choices each; changing choice costs `switch`. By hand:
    # switch 2: 0-0-0 costs 0 + 3 + 0 = 3, the cheapest (0-1-0: 0 + 0 + 0 + 2 + 2 = 4,
    # 1-1-1: 2 + 0 + 2 = 4, 1-1-0 and 0-1-1: 4 and 6); switch 1: 0-1-0 costs 2, below 3.
    unary = [[0.0, 2.0], [3.0, 0.0], [0.0, 2.0]]
    for switch, want_path, want_cost in ((2.0, [0, 0, 0], 3.0), (1.0, [0, 1, 0], 2.0)):
        path, cost = viterbi(unary, [[[0.0, switch], [switch, 0.0]]] * 2)
        assert path == want_path and cost == pytest.approx(want_cost)


# --- the filters -----------------------------------------------------------------------


def test_one_euro_with_beta_zero_is_the_exponential_low_pass_of_its_cut_off() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(50, 3))
    rate, cutoff = 30.0, 2.0
    alpha = 1.0 / (1.0 + rate / (2 * math.pi * cutoff))  # Casiez et al. 2012, eq. for alpha
    want = [x[0]]
    for v in x[1:]:
        want.append(want[-1] + alpha * (v - want[-1]))
    np.testing.assert_allclose(one_euro(x, rate, OneEuro(cutoff, 0.0)), want, rtol=0, atol=1e-12)


def test_one_euro_keeps_a_constant_and_passes_when_off() -> None:
    np.testing.assert_array_equal(one_euro(np.full((10, 2), 7.5), 30.0, OneEuro()), np.full((10, 2), 7.5))
    x = np.arange(10.0)
    np.testing.assert_array_equal(one_euro(x, 30.0, OneEuro(math.inf)), x)


def test_one_euro_restarts_after_a_gap() -> None:
    x = np.array([0.0, 0.0, np.nan, 10.0, 10.0])
    y = one_euro(x, 30.0, OneEuro())
    assert np.isnan(y[2]) and y[3] == 10.0 and y[4] == 10.0


def test_quaternion_smoothing_ignores_the_sign_of_each_quaternion() -> None:
    rng = np.random.default_rng(2)
    angles = np.cumsum(rng.normal(0, 0.05, (40, 3)), axis=0)
    q = Rotation.from_rotvec(angles).as_quat()
    signs = rng.choice([-1.0, 1.0], size=(40, 1))
    a = smooth_quaternions(q, 30.0, OneEuro(1.0, 0.1))
    b = smooth_quaternions(q * signs, 30.0, OneEuro(1.0, 0.1))
    np.testing.assert_allclose(np.linalg.norm(b, axis=1), 1.0, atol=1e-12)
    # the same rotations: q and -q are one
    np.testing.assert_allclose(np.abs(np.sum(a * b, axis=1)), 1.0, atol=1e-12)
    # and smoothing a slow turn stays near it (within the lag of a 1 Hz filter)
    gap = (Rotation.from_quat(a) * Rotation.from_quat(q).inv()).magnitude()
    assert gap.max() < 0.5


# --- the marks file --------------------------------------------------------------------


def _clip_lines(frames: int = 12, **kw: object) -> list[str]:
    return [json.dumps(line) for line in clip_marks(CLIP, frames, **kw).lines]  # type: ignore[arg-type]


def test_frames_without_marks_are_interpolated_between_keyframes() -> None:
    lines = _clip_lines(9)
    a, b = json.loads(lines[2]), json.loads(lines[6])
    holed = [*lines[:3], "{}", "{}", "{}", *lines[6:]]
    marked = parse_marks(holed)
    assert marked.interpolated == [False, False, False, True, True, True, False, False, False]
    mid = marked.requests[4]  # halfway between frames 2 and 6
    for got, ma, mb in zip(mid.orient, a["orient"], b["orient"], strict=True):
        assert got.joint == ma["joint"]
        np.testing.assert_allclose(got.xy, (np.array(ma["xy"]) + np.array(mb["xy"])) / 2, atol=1e-9)
    via = mid.targets[0].via[0]
    want = (np.array(a["targets"][0]["via"][0]["xy"]) + np.array(b["targets"][0]["via"][0]["xy"])) / 2
    np.testing.assert_allclose(via.xy, want, atol=1e-9)


def test_trailing_frames_hold_the_last_keyframe() -> None:
    lines = _clip_lines(3)
    marked = parse_marks([*lines, "{}"])
    assert marked.requests[3] == marked.requests[2] and marked.interpolated[-1]


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d["orient"][1].update(xy=[5000, 1]), "line 3 (frame 2): orient[1].xy"),
        (lambda d: d.update(camera={"model": "perspective", "focal_px": 900}), "line 3 (frame 2): camera"),
        (lambda d: d.update(colour="red"), "line 3 (frame 2): colour"),
        (lambda d: d.pop("orient"), "line 3 (frame 2): orient"),
        (lambda d: d["orient"][0].update(joint="Nose"), "line 3 (frame 2): orient[0].joint"),
    ],
)
def test_a_bad_line_names_its_line_frame_and_field(edit, field: str) -> None:
    lines = _clip_lines(4)
    bad = json.loads(lines[2])
    edit(bad)
    lines[2] = json.dumps(bad)
    actor = Actor.load(CLIP)
    with pytest.raises(InputError) as e:
        marked = parse_marks(lines)
        solve_sequence(actor, marked)  # an unknown joint is the actor's to find
    assert e.value.field == field


def test_the_first_line_must_be_a_whole_request() -> None:
    lines = _clip_lines(2)
    with pytest.raises(InputError) as e:
        parse_marks(["{}", *lines])
    assert e.value.field.startswith("line 1 (frame 0): ")
    with pytest.raises(InputError, match=r"^line 2 \(frame 1\): not JSON"):
        parse_marks([lines[0], "{oops"])


def test_a_first_frame_without_marks_holds_the_first_keyframe() -> None:
    lines = _clip_lines(3)
    first = json.loads(lines[0])
    header = {k: v for k, v in first.items() if k not in ("orient", "targets")}
    marked = parse_marks([json.dumps(header), lines[1], "{}", lines[2]])
    assert marked.interpolated == [True, False, True, False]
    assert marked.requests[0] == marked.requests[1] == parse_marks([lines[0], lines[1]]).requests[1]
    assert marked.header.image == marked.requests[1].image
    with pytest.raises(InputError, match=r"^marks: no frame has marks"):
        parse_marks([json.dumps(header), "{}"])
    with pytest.raises(InputError, match=r"^line 1 \(frame 0\): colour: unknown field"):
        parse_marks([json.dumps({**header, "colour": "red"}), lines[1]])


# --- solving and writing ---------------------------------------------------------------


def test_frame_by_frame_is_what_pose_gives_each_frame() -> None:
    clip = clip_marks(CLIP, 5)
    marked = parse_marks([json.dumps(line) for line in clip.lines])
    seq = solve_sequence(clip.actor, marked, frame_by_frame(SequenceOptions()))
    for f, req in zip(seq.frames, marked.requests, strict=True):
        want = pose(clip.actor, req).solutions[0]
        np.testing.assert_allclose(f.positions, want.positions, atol=1e-9)
        assert f.view == 0 and f.limbs == dict(want.limbs)
        # Unsmoothed, the frame's pose is the core's solution: scored alike, from the start
        # rebuilt with the limbs at rest.
        terms = f.scores["plausibility"]
        for key in ("balance_j", "intersection_j", "comfort_j", "score_j"):
            assert terms[key] == pytest.approx(getattr(want.plausibility, key), rel=1e-9, abs=1e-9), key


def test_temporal_is_smoother_and_flips_less_than_frame_by_frame() -> None:
    # Issue 12's targets are over many clips (docs/performance.md); on this one short clip
    # the test asks for the smoothing (accel at most a third), fewer flips, and a
    # PA-MPJPE within 10 % of frame by frame's (measured: 31.5 against 30.4 mm).
    clip = clip_marks(CLIP, 60, noise_px=2.0)
    marked = parse_marks([json.dumps(line) for line in clip.lines])
    options = SequenceOptions()
    each = score(
        np.array([f.positions for f in solve_sequence(clip.actor, marked, frame_by_frame(options)).frames]),
        clip,
    )
    temporal = score(
        np.array([f.positions for f in solve_sequence(clip.actor, marked, options).frames]), clip
    )
    assert temporal.pa_mpjpe_mm <= 1.1 * each.pa_mpjpe_mm
    assert temporal.accel_error_mm <= each.accel_error_mm / 3
    assert temporal.flip_rate < each.flip_rate


def test_the_command_lines_defaults_are_the_sequence_options() -> None:
    from sketchpose import cli
    from sketchpose.sequence import Weights

    d = SequenceOptions()
    assert {k: getattr(Weights(), k) for k in cli.VIDEO_WEIGHTS} == cli.VIDEO_WEIGHTS
    assert {k: (getattr(d, k).min_cutoff, getattr(d, k).beta) for k in cli.VIDEO_FILTERS} == cli.VIDEO_FILTERS
    assert {k: getattr(d, k) for k in cli.VIDEO_DEFAULTS} == cli.VIDEO_DEFAULTS
    assert all(getattr(d, k).two_way for k in cli.VIDEO_FILTERS)
    assert cli.VIDEO_OUTPUTS == DEFAULT_OUTPUTS


def test_eval_mocap_sequence_reports_both_modes(tmp_path: Path) -> None:
    run = _cli("eval", "mocap", "--sequence", str(CLIP), "--frames", "12", "-o", "out", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    report = (tmp_path / "out" / "report.md").read_text()
    for mode in ("per-frame", "temporal"):
        assert f"| {CLIP.stem} | 12 | {mode} |" in report
    assert "flip rate < 1 %" in report


@pytest.mark.parametrize("which", ["rig", "default"])
def test_the_tracks_are_the_one_frame_exporters_frames(which: str) -> None:
    clip = clip_marks(CLIP, 4)
    actor = clip.actor if which == "rig" else Actor.default()
    lines = clip.lines if which == "rig" else [default_marks(line) for line in clip.lines]
    seq = solve_sequence(actor, parse_marks([json.dumps(line) for line in lines]))
    _, translations, rotations = _rig_tracks(seq)
    for t, f in enumerate(seq.frames):
        posed = Posed(f.local_rotations, f.positions[0])
        want_t, want_r = _rig_pose(actor, posed) if which == "rig" else actor_bvh_frame(actor, posed)
        np.testing.assert_allclose(translations[t][: len(want_t)], want_t, atol=1e-9)
        same = np.abs(np.sum(rotations[t] * want_r, axis=1))
        np.testing.assert_allclose(same, 1.0, atol=1e-9)


def _fk(bvh, k: int) -> np.ndarray:
    """Joint positions (file units) of frame ``k``, by forward kinematics written here."""
    translations, rotations = bvh.frame(k)
    world: list[Rotation] = []
    positions = np.zeros((len(bvh.joints), 3))
    for i, j in enumerate(bvh.joints):
        r = Rotation.from_quat(rotations[i])
        if j.parent is None:
            world.append(r)
            positions[i] = translations[i]
        else:
            world.append(world[j.parent] * r)
            positions[i] = positions[j.parent] + world[j.parent].apply(translations[i])
    return positions


def test_video_writes_an_animation_whose_joints_are_the_results(tmp_path: Path) -> None:
    clip = clip_marks(CLIP, 20, keyframe_every=3)
    lines = [{**clip.lines[0], "actor": CLIP.name}, *clip.lines[1:]]
    (tmp_path / CLIP.name).write_bytes(CLIP.read_bytes())
    marks = write_marks(lines, tmp_path / "marks.jsonl")
    run = _cli("video", str(marks), "-o", str(tmp_path / "out"), "--fps", "25", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "frames/s" in run.stdout
    out = tmp_path / "out"
    names = {p.name for p in out.iterdir()}
    assert {"animation.bvh", "animation.glb", "report.md", "result.jsonl", "residual.png"} <= names
    bvh = read_bvh(out / "animation.bvh")
    rows = [json.loads(line) for line in (out / "result.jsonl").read_text().splitlines()]
    assert len(bvh.motion) == len(rows) == len(lines)
    assert bvh.frame_time == pytest.approx(1 / 25)
    actor = Actor.load(CLIP)
    binding = actor.binding
    assert binding is not None
    model_from_file = Rotation.from_quat(binding.model_from_file)
    for k, row in enumerate(rows):
        assert row["frame"] == k and row["interpolated"] == (k % 3 != 0 and k != len(lines) - 1)
        response = PoseResponse.model_validate(row["response"])
        joints = response.solutions[0].joints
        got = model_from_file.apply(_fk(bvh, k)[binding.joints] * binding.unit_m)
        want = np.array([joints[n].position for n in actor.names])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    report = (out / "report.md").read_text()
    assert "## Chosen alternative over time" in report and f"| {len(rows) - 1} |" in report
    # the GLB holds one clip of every frame at the frame rate
    gltf = pygltflib.GLTF2.load_from_bytes((out / "animation.glb").read_bytes())
    clip_times = gltf.accessors[gltf.animations[0].samplers[0].input]
    assert clip_times.count == len(rows) and clip_times.max[0] == pytest.approx(
        (len(rows) - 1) / 25, rel=1e-6
    )


def test_video_on_the_default_actor_writes_its_own_hierarchy(tmp_path: Path) -> None:
    clip = clip_marks(CLIP, 6)
    marks = write_marks([default_marks(line) for line in clip.lines], tmp_path / "marks.jsonl")
    run = _cli("video", str(marks), "-o", "out", "--start", "1", "--end", "5", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    bvh = read_bvh(tmp_path / "out" / "animation.bvh")
    rows = [json.loads(line) for line in (tmp_path / "out" / "result.jsonl").read_text().splitlines()]
    assert len(rows) == len(bvh.motion) == 4
    names = Actor.default().names
    assert bvh.names == names
    for k, row in enumerate(rows):
        want = np.array([row["response"]["solutions"][0]["joints"][n]["position"] for n in names])
        np.testing.assert_allclose(_fk(bvh, k) * 0.01, want, rtol=0, atol=1e-6)


def test_a_bad_line_exits_2_with_one_line_and_writes_nothing(tmp_path: Path) -> None:
    lines = clip_marks(CLIP, 5).lines
    lines[3]["targets"][0]["xy"] = [1.0, "up"]
    marks = write_marks(lines, tmp_path / "marks.jsonl")
    run = _cli("video", str(marks), "-o", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0
    assert "line 4 (frame 3): targets[0].xy" in run.stderr
    assert not (tmp_path / "out").exists()


# --- the depth-sign hold ---------------------------------------------------------------


def _arm_swung(actor: Actor, degrees: list[float]) -> np.ndarray:
    """Poses ``(frames, joints, 4)`` of the default actor at rest, its straight left arm
    (along +x) turned about the vertical by each frame's angle: forward or back of the
    image plane (z) by that much."""
    rest = np.array([j["rest_rotation"] for j in actor.joints], dtype=np.float64)
    arm = actor.index("LeftArm")
    out = np.tile(rest, (len(degrees), 1, 1))
    for t, deg in enumerate(degrees):
        # the shoulder's parent is at rest, so a world turn is this local turn
        world = Rotation.from_quat(actor.forward(rest)[1][actor.parents[arm]])
        turn = Rotation.from_euler("y", deg, degrees=True)
        out[t, arm] = (world.inv() * turn * world * Rotation.from_quat(rest[arm])).as_quat()
    return out


def _upper_arm_depth(actor: Actor, local: np.ndarray) -> np.ndarray:
    p = np.array([actor.forward(q)[0] for q in local])
    return p[:, actor.index("LeftForeArm"), 2] - p[:, actor.index("LeftArm"), 2]


def test_a_segment_near_the_picture_keeps_its_depth_sign_and_its_marks() -> None:
    from sketchpose.sequence.depth import hold_depth_signs

    actor = Actor.default()
    chain = [actor.index(j) for j in ("LeftArm", "LeftForeArm")]  # the upper arm alone
    # 6 degrees off the picture on one side, on the other in frames 3 and 4 (what two
    # pixels of noise can do to an arm near the image plane); in frame 8, 50 degrees on the
    # other side, beyond the 30-degree band: a pose the marks say, which stays. By hand,
    # each mirror of 6 degrees costs sin 6 / sin 30 = 0.21 and a sign change 3: the seven
    # frames on the first side all turn to frame 8's (1.46), cheaper than any change
    degrees = [-6.0, -6.0, -6.0, 6.0, 6.0, -6.0, -6.0, -6.0, 50.0, -6.0]
    local = _arm_swung(actor, degrees)
    before = _upper_arm_depth(actor, local)
    held, mirrored = hold_depth_signs(actor, local, np.zeros((len(local), 3)), [chain], 30.0, 3.0)
    after = _upper_arm_depth(actor, held)
    flips = lambda dz: int((np.sign(dz[1:]) != np.sign(dz[:-1])).sum())  # noqa: E731
    assert flips(before) == 4 and mirrored == 7
    assert flips(after) == 0 and np.sign(after[0]) == np.sign(before[8])
    np.testing.assert_allclose(np.abs(after), np.abs(before), atol=1e-6)  # mirrored, not moved
    for t in range(len(local)):
        p, q = actor.forward(local[t])[0][chain], actor.forward(held[t])[0][chain]
        assert np.abs(p[:, :2] - q[:, :2]).max() < 0.01  # the picture: every mark where it was
        if t in (3, 4, 8):
            np.testing.assert_array_equal(held[t], local[t])


def test_the_depth_sign_hold_is_off_by_default_and_leaves_clear_segments() -> None:
    from sketchpose.sequence.depth import hold_depth_signs

    actor = Actor.default()
    chain = [actor.index(j) for j in ("LeftArm", "LeftForeArm", "LeftHand")]
    local = _arm_swung(actor, [-40.0, 40.0, -40.0, 40.0])  # beyond the band: the marks' word
    assert SequenceOptions().depth_band_deg == 0
    held, mirrored = hold_depth_signs(actor, local, np.zeros((4, 3)), [chain], 30.0, 3.0)
    assert mirrored == 0 and np.array_equal(held, local)


def test_video_writes_the_outputs_asked_for_and_drops_an_old_sets_others(tmp_path: Path) -> None:
    clip = clip_marks(CLIP, 4)
    marks = write_marks([default_marks(line) for line in clip.lines], tmp_path / "marks.jsonl")
    assert _cli("video", str(marks), "-o", "out", "-q", cwd=tmp_path).returncode == 0
    default = {"animation.bvh", "animation.glb", "result.jsonl", "report.md"}
    plots = {"residual.png", "alternatives.png", "angles.png"}
    assert {p.name for p in (tmp_path / "out").iterdir()} == default | plots  # no overlay.mp4
    run = _cli("video", str(marks), "-o", "out", "-q", "--outputs", "bvh", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert {p.name for p in (tmp_path / "out").iterdir()} == {"animation.bvh"}
    bad = _cli("video", str(marks), "-o", "out", "--outputs", "bvh,gif", cwd=tmp_path)
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1].startswith(
        "sketchpose: error: --outputs: unknown output"
    )
    assert {p.name for p in (tmp_path / "out").iterdir()} == {"animation.bvh"}


def test_frames_solved_together_are_each_frame_solved_alone() -> None:
    from sketchpose.api import pose_frames

    clip = clip_marks(CLIP, 5)
    marked = parse_marks([json.dumps(line) for line in clip.lines])
    together = pose_frames(clip.actor, marked.requests, views=2, workers=2)
    for req, views in zip(marked.requests, together, strict=True):
        assert len(views) == min(2, 1 + len(views[0].alternatives))
        for v, got in enumerate(views):
            alone = pose(clip.actor, req, view=v)
            assert got.orientation.residual_px == alone.orientation.residual_px
            for a, b in zip(got.solutions, alone.solutions, strict=True):
                np.testing.assert_array_equal(a.local_rotations, b.local_rotations)
