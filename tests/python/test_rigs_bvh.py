"""BVH rigs: the strict reader, round trips, forward kinematics and bad files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import sketchpose as sp
from sketchpose.rigs import RigError, frame_placement
from sketchpose.rigs.actor_from_rig import rig_actor_joints
from sketchpose.rigs.bvh import format_bvh, parse_bvh, read_bvh
from sketchpose.rigs.export import Posed, export_bvh
from sketchpose.rigs.load import rig_from_bvh

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


@pytest.fixture(scope="module")
def clip_actor() -> sp.Actor:
    return sp.Actor.load(CLIP)


def _same_rotation(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    dots = np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1))
    assert np.all(dots > 1.0 - tol), dots.min()


def test_text_round_trip_is_exact() -> None:
    bvh = read_bvh(CLIP)
    again = parse_bvh(format_bvh(bvh))
    assert again.names == bvh.names
    assert [j.parent for j in again.joints] == [j.parent for j in bvh.joints]
    assert [j.channels for j in again.joints] == [j.channels for j in bvh.joints]
    assert all(np.array_equal(a.offset, b.offset) for a, b in zip(again.joints, bvh.joints, strict=True))
    assert np.array_equal(again.motion, bvh.motion)
    assert again.frame_time == bvh.frame_time


def test_the_clip_is_read_as_its_header_says() -> None:
    bvh = read_bvh(CLIP)
    assert len(bvh.joints) == 31 and bvh.motion.shape == (125, 96)
    assert bvh.joints[0].channels[:3] == ("Xposition", "Yposition", "Zposition")
    assert bvh.joints[0].rotation_order == "ZYX"


def test_cmu_units_and_axes_are_detected(clip_actor: sp.Actor) -> None:
    binding = clip_actor.binding
    assert binding is not None
    assert binding.unit == "cmu"
    assert 1.2 < binding.stature_m < 2.0
    np.testing.assert_allclose(binding.model_from_file, [0, 0, 0, 1])
    # Fingers and thumbs have no role below them: they stay in the file, out of the actor.
    assert "LThumb" not in clip_actor.names and "LeftWrist" in clip_actor.names
    assert sp.Actor.load(CLIP, unit="inch").binding.unit == "inch"


def _independent_fk(text: str, frame: int) -> dict[str, np.ndarray]:
    """World joint positions of one frame from the raw text, with 4x4 matrices and
    explicit axis rotations (no code shared with sketchpose)."""
    tokens = text.split()
    joints: list[tuple[str, int | None, np.ndarray, list[str]]] = []
    stack: list[int | None] = []
    k = 0
    while tokens[k] != "MOTION":
        tok = tokens[k]
        if tok in ("ROOT", "JOINT"):
            joints.append((tokens[k + 1], stack[-1] if stack else None, np.zeros(3), []))
            k += 2
        elif tok == "End":
            joints.append(("end", stack[-1], np.zeros(3), []))
            k += 2
        elif tok == "{":
            stack.append(len(joints) - 1)
            k += 1
        elif tok == "}":
            stack.pop()
            k += 1
        elif tok == "OFFSET":
            joints[-1][2][:] = [float(x) for x in tokens[k + 1 : k + 4]]
            k += 4
        elif tok == "CHANNELS":
            n = int(tokens[k + 1])
            joints[-1][3].extend(tokens[k + 2 : k + 2 + n])
            k += 2 + n
        else:
            k += 1
    frames = int(tokens[k + 2])
    values = np.array(tokens[k + 6 :], dtype=float).reshape(frames, -1)[frame]

    def axis_matrix(axis: str, degrees: float) -> np.ndarray:
        c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
        m = np.eye(4)
        i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    world: list[np.ndarray] = []
    out: dict[str, np.ndarray] = {}
    v = 0
    for name, parent, offset, channels in joints:
        local = np.eye(4)
        local[:3, 3] = offset
        for ci, c in enumerate(channels):
            if c.endswith("position"):
                local[{"X": 0, "Y": 1, "Z": 2}[c[0]], 3] = values[v + ci]
        for ci, c in enumerate(channels):
            if c.endswith("rotation"):
                local = local @ axis_matrix(c[0], values[v + ci])
        v += len(channels)
        m = local if parent is None else world[parent] @ local
        world.append(m)
        if name != "end":
            out[name] = m[:3, 3]
    return out


@pytest.mark.parametrize("frame", [0, 40, 124])
def test_forward_kinematics_matches_an_independent_reading(clip_actor: sp.Actor, frame: int) -> None:
    binding = clip_actor.binding
    assert binding is not None
    expected = _independent_fk(CLIP.read_text(), frame)
    local, shift = frame_placement(binding, *binding.rig.source.frame(frame))
    positions, _ = clip_actor.forward(local, None, shift)
    got = positions / binding.unit_m  # model frame = file frame here (identity axes)
    for i, name in enumerate(clip_actor.names):
        np.testing.assert_allclose(got[i], expected[name], atol=1e-9, err_msg=name)


def test_import_export_import_keeps_hierarchy_offsets_and_rotations(
    clip_actor: sp.Actor, tmp_path: Path
) -> None:
    binding = clip_actor.binding
    assert binding is not None
    source = binding.rig.source
    translations, rotations = source.frame(77)
    local, shift = frame_placement(binding, translations, rotations)
    positions, _ = clip_actor.forward(local, None, shift)
    path = tmp_path / "out.bvh"
    path.write_text(export_bvh(clip_actor, Posed(local, positions[0])))
    again = read_bvh(path)
    assert again.names == source.names
    assert [j.parent for j in again.joints] == [j.parent for j in source.joints]
    assert [j.channels for j in again.joints] == [j.channels for j in source.joints]
    for a, b in zip(again.joints, source.joints, strict=True):
        np.testing.assert_allclose(a.offset, b.offset, atol=1e-9)
    t2, r2 = again.frame(0)
    np.testing.assert_allclose(t2[0], translations[0], atol=1e-6)
    kept = binding.joints
    _same_rotation(r2[kept], rotations[kept], 1e-12)
    # Joints outside the actor (fingers) are written at rest.
    dropped = [j for j in range(len(source.joints)) if j not in kept]
    _same_rotation(r2[dropped], np.tile([0, 0, 0, 1.0], (len(dropped), 1)), 1e-12)
    # Read back as an actor, it is the same actor.
    b = sp.Actor.load(path)
    assert b.names == clip_actor.names
    np.testing.assert_allclose(b.rest_positions(), clip_actor.rest_positions(), atol=1e-9)


def test_the_default_actor_survives_bvh(tmp_path: Path) -> None:
    """Exported as BVH and read back, the default actor gets its own roles, limits and
    masses back (the role table maps onto the default's joints, frames unchanged)."""
    actor = sp.Actor.default()
    posed = Posed.rest(actor)
    path = tmp_path / "default.bvh"
    path.write_text(export_bvh(actor, posed))
    again = sp.Actor.load(path)
    assert again.binding is not None and again.binding.unit == "cm"
    assert again.names == actor.names
    np.testing.assert_allclose(again.rest_positions(), actor.rest_positions(), atol=1e-9)
    for a, b in zip(again.joints, actor.joints, strict=True):
        assert a["torso"] == b["torso"], a["name"]
        assert a["mass_kg"] == pytest.approx(b["mass_kg"]), a["name"]
        assert a["limit"]["type"] == b["limit"]["type"], a["name"]
        for key in ("axis", "ref", "swing", "twist", "range"):
            if key in b["limit"]:
                np.testing.assert_allclose(a["limit"][key], b["limit"][key], atol=1e-9, err_msg=a["name"])
        # Centres of mass scale with the measured stature (1.5 % short: the soles are not joints).
        np.testing.assert_allclose(a["com_local"], b["com_local"], atol=0.004)


def test_a_posed_default_actor_round_trips(tmp_path: Path) -> None:
    actor = sp.Actor.default()
    rng = np.random.default_rng(3)
    local = Rotation.from_rotvec(rng.normal(scale=0.4, size=(len(actor), 3))).as_quat()
    positions, world = actor.forward(local, None, np.array([0.1, 0.0, -0.2]))
    posed = Posed(np.vstack([world[:1], local[1:]]), positions[0])
    path = tmp_path / "posed.bvh"
    path.write_text(export_bvh(actor, posed))
    again = sp.Actor.load(path)
    binding = again.binding
    assert binding is not None
    l2, shift = frame_placement(binding, *binding.rig.source.frame(0))
    p2, _ = again.forward(l2, None, shift)
    file_from_model = Rotation.from_quat(binding.model_from_file).inv()  # axes detected on the posed file
    np.testing.assert_allclose(file_from_model.apply(p2), positions, atol=1e-6)


BAD = {
    "empty": ("", "ends early"),
    "no hierarchy": ("MOTION\nFrames: 0\nFrame Time: 0.1\n", "expected 'HIERARCHY'"),
    "truncated": (None, "ends early"),
    "nan offset": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 nan 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n",
        "finite",
    ),
    "bad count": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 4 Xrotation Yrotation Zrotation Xposition\n}\n",
        "4 channels",
    ),
    "two rotations": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Xrotation Yrotation\n}\n",
        "2 rotation",
    ),
    "too few values": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\nFrames: 2\n"
        "Frame Time: 0.1\n1 2 3\n",
        "2 frames x 3 channels",
    ),
    "huge count": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
        "Frames: 99999999999999\nFrame Time: 0.1\n1 2 3\n",
        "the file has 3",
    ),
    "nan motion": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\nFrames: 1\n"
        "Frame Time: 0.1\n1 inf 3\n",
        "finite",
    ),
    "two roots": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nROOT b\n",
        "expected 'MOTION'",
    ),
    "duplicate name": (
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nJOINT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\n",
        "used twice",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_files_give_one_clear_error(case: str) -> None:
    text, words = BAD[case]
    if text is None:
        full = CLIP.read_text()
        text = full[: full.rfind("\n", 0, 3000)]
    with pytest.raises(RigError) as info:
        parse_bvh(text, "bad.bvh")
    message = str(info.value)
    assert message.startswith("actor: bad.bvh: line ") and words in message and "\n" not in message
    assert isinstance(info.value, ValueError) and info.value.field == "actor"


def test_not_utf8_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "x.bvh"
    path.write_bytes(b"HIERARCHY\xff\xfe")
    with pytest.raises(RigError, match="not a text file"):
        read_bvh(path)


_LINES = CLIP.read_text().splitlines()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["drop", "dup", "swap", "junk", "cut"]),
            st.integers(0, len(_LINES) - 1),
            st.sampled_from(["nan", "{", "}", "JOINT", "1e999", "-", "CHANNELS 9", "End Site", "x"]),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_mutated_files_load_or_fail_cleanly(mutations: list[tuple[str, int, str]]) -> None:
    lines = list(_LINES)
    for kind, at, junk in mutations:
        at %= len(lines)
        if kind == "drop":
            del lines[at]
        elif kind == "dup":
            lines.insert(at, lines[at])
        elif kind == "swap" and at + 1 < len(lines):
            lines[at], lines[at + 1] = lines[at + 1], lines[at]
        elif kind == "junk":
            words = lines[at].split()
            words[len(words) // 2 : len(words) // 2 + 1] = [junk]
            lines[at] = " ".join(words)
        elif kind == "cut":
            lines = lines[:at]
        if not lines:
            lines = [""]
    text = "\n".join(lines)
    try:
        bvh = parse_bvh(text, "mutated.bvh")
    except RigError as e:
        assert str(e).startswith("actor: mutated.bvh: line ") and "\n" not in str(e)
        return
    assert np.all(np.isfinite(bvh.motion))
    try:  # a file that parses becomes an actor, or a clear error
        joints, _ = rig_actor_joints(rig_from_bvh(bvh, "mutated"))
    except RigError as e:
        assert "\n" not in str(e)
        return
    assert sp.Actor(joints).names
