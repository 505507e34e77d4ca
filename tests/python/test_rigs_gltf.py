"""glTF/GLB rigs: reading skins, posed GLBs that read back to the same pose, bad files."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from support.glb import read_glb, write_glb

import sketchpose as sp
from sketchpose.rigs import RigError
from sketchpose.rigs.export import Posed
from sketchpose.rigs.gltf import export_glb

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "testdata" / "rigs" / "RobotExpressive.glb"
CLIP = ROOT / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


@pytest.fixture(scope="module")
def robot() -> sp.Actor:
    return sp.Actor.load(ROBOT)


def _random_pose(actor: sp.Actor, seed: int) -> tuple[Posed, np.ndarray]:
    """A random pose and the world positions it gives (independently of the exporters)."""
    rng = np.random.default_rng(seed)
    rest = Rotation.from_quat([j["rest_rotation"] for j in actor.joints])
    local = (rest * Rotation.from_rotvec(rng.normal(scale=0.5, size=(len(actor), 3)))).as_quat()
    shift = rng.normal(scale=0.3, size=3)
    positions, _ = actor.forward(local, None, shift)
    return Posed(local, positions[0]), positions


def _in_file_axes(actor: sp.Actor, positions: np.ndarray) -> np.ndarray:
    """Positions in the rig file's axes (a posed file may read back with other detected axes)."""
    if actor.binding is None:
        return positions
    return Rotation.from_quat(actor.binding.model_from_file).inv().apply(positions)


def test_the_robot_skin_is_read(robot: sp.Actor) -> None:
    binding = robot.binding
    assert binding is not None and binding.unit == "m"
    assert binding.roles["UpperArm.L"] == "l_shoulder" and binding.roles["LowerLeg.R"] == "r_knee"
    head = robot.names.index("Head")
    positions = robot.rest_positions()
    assert positions[head, 1] > positions[robot.names.index("Hips"), 1] > 0
    # Left is +X after the armature's -90 deg turn and x100 scale are folded in.
    assert positions[robot.names.index("UpperArm.L"), 0] > 0.2


def test_a_posed_glb_reads_back_as_the_same_pose(robot: sp.Actor, tmp_path: Path) -> None:
    posed, positions = _random_pose(robot, 1)
    path = tmp_path / "posed.glb"
    path.write_bytes(export_glb(robot, posed))
    again = sp.Actor.load(path)
    assert again.names == robot.names
    np.testing.assert_allclose(  # float32 in the file
        _in_file_axes(again, again.rest_positions()), _in_file_axes(robot, positions), atol=1e-5
    )
    gltf = pygltflib.GLTF2().load(str(path))
    clip = gltf.animations[0]
    assert clip.name == "sketchpose" and len(gltf.animations) == 15  # its 14 clips are kept
    assert {c.target.path for c in clip.channels} == {"rotation", "translation"}
    # The clip holds the same rotation as the node.
    channel = next(c for c in clip.channels if c.target.path == "rotation")
    accessor = gltf.accessors[clip.samplers[channel.sampler].output]
    view = gltf.bufferViews[accessor.bufferView]
    value = struct.unpack_from("<4f", gltf.binary_blob(), view.byteOffset)
    np.testing.assert_allclose(value, gltf.nodes[channel.target.node].rotation, atol=1e-6)


def test_a_gltf_with_an_embedded_buffer_is_read_and_written(robot: sp.Actor, tmp_path: Path) -> None:
    gltf = pygltflib.GLTF2().load(str(ROBOT))
    gltf.convert_buffers(pygltflib.BufferFormat.DATAURI)
    path = tmp_path / "robot.gltf"
    gltf.save(str(path))
    text = sp.Actor.load(path)
    assert text.names == robot.names
    np.testing.assert_allclose(text.rest_positions(), robot.rest_positions(), atol=1e-12)
    posed, positions = _random_pose(text, 4)
    out = tmp_path / "posed.glb"
    out.write_bytes(export_glb(text, posed))
    again = sp.Actor.load(out)
    np.testing.assert_allclose(
        _in_file_axes(again, again.rest_positions()), _in_file_axes(text, positions), atol=1e-5
    )


@pytest.mark.parametrize("source", ["default", "bvh"])
def test_capsule_glb_reads_back_as_the_same_pose(source: str, tmp_path: Path) -> None:
    actor = sp.Actor.default() if source == "default" else sp.Actor.load(CLIP)
    actor.binding = None  # any actor without a GLB of its own is written as capsule bones
    posed, positions = _random_pose(actor, 2)
    path = tmp_path / "capsules.glb"
    path.write_bytes(export_glb(actor, posed))
    again = sp.Actor.load(path)
    assert again.names == actor.names
    np.testing.assert_allclose(_in_file_axes(again, again.rest_positions()), positions, atol=1e-5)
    gltf = pygltflib.GLTF2().load(str(path))
    primitive = gltf.meshes[0].primitives[0]
    assert gltf.accessors[primitive.attributes.POSITION].count > 8 * len(actor)
    assert gltf.skins[0].joints == list(range(len(actor)))


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.pop("skins"), "no skin"),
        (lambda d: d["nodes"][3].setdefault("children", []).append(2), "two parents"),
        (lambda d: d["nodes"][2].setdefault("children", []).append(2), "two parents"),
        (lambda d: d["nodes"][8].update(scale=[1, 2, 1]), "is scaled"),
        (lambda d: d["skins"][0].update(joints=[999]), "does not exist"),
    ],
)
def test_bad_glbs_are_refused_with_the_feature_named(change, words: str, tmp_path: Path) -> None:
    doc, rest = read_glb(ROBOT.read_bytes())
    change(doc)
    path = tmp_path / "bad.glb"
    path.write_bytes(write_glb(doc, rest))
    with pytest.raises(RigError, match=words):
        sp.Actor.load(path)


def test_cycles_are_refused(tmp_path: Path) -> None:
    doc, rest = read_glb(ROBOT.read_bytes())
    assert doc["nodes"][1]["children"] == [2]  # RobotArmature holds the root bone
    doc["nodes"][0]["children"].remove(1)
    doc["nodes"][2]["children"].append(1)  # and now the root bone holds RobotArmature
    path = tmp_path / "cycle.glb"
    path.write_bytes(write_glb(doc, rest))
    with pytest.raises(RigError, match="the node graph has a cycle"):
        sp.Actor.load(path)


_ROBOT_BYTES = ROBOT.read_bytes()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(st.integers(0, len(_ROBOT_BYTES) - 1), st.integers(0, 255)), min_size=1, max_size=6),
    st.integers(0, len(_ROBOT_BYTES)),
)
def test_mutated_glbs_load_or_fail_cleanly(tmp_path_factory, edits: list[tuple[int, int]], cut: int) -> None:
    data = bytearray(_ROBOT_BYTES[: max(cut, 1)])
    for at, value in edits:
        if at < len(data):
            data[at] = value
    path = tmp_path_factory.mktemp("fuzz") / "m.glb"
    path.write_bytes(bytes(data))
    try:
        actor = sp.Actor.load(path)
    except RigError as e:
        assert "\n" not in str(e)
        return
    assert np.all(np.isfinite(actor.rest_positions()))
