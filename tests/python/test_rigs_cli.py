"""The rig commands as a user runs them: actor FILE, convert, pose --format."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pygltflib
from scipy.spatial.transform import Rotation

import sketchpose as sp
from sketchpose.rigs.bvh import read_bvh

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"
ROBOT = ROOT / "testdata" / "rigs" / "RobotExpressive.glb"


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


def test_actor_json_has_the_default_actors_shape() -> None:
    default = json.loads(run("actor", "default", "--json").stdout)
    for path in (CLIP, ROBOT):
        r = run("actor", str(path), "--json")
        assert r.returncode == 0, r.stderr
        doc = json.loads(r.stdout)
        assert doc.keys() == default.keys()
        assert doc["joints"][0].keys() == default["joints"][0].keys()
        assert doc["name"] == path.stem


def test_actor_errors_are_one_line_with_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT a\n{\nOFFSET 0 0\n")
    for args in (
        ["actor", str(bad)],
        ["actor", "nosuch.bvh"],
        ["actor", "robot"],
        ["actor", str(CLIP), "--unit", "ft"],
    ):
        r = run(*args)
        assert r.returncode == 2, args
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert "line 4" in run("actor", str(bad)).stderr


def test_convert_between_formats(tmp_path: Path) -> None:
    glb, bvh, pose = tmp_path / "a.glb", tmp_path / "b.bvh", tmp_path / "c.json"
    assert run("convert", str(CLIP), str(glb), "--frame", "60").returncode == 0
    assert run("convert", str(glb), str(bvh)).returncode == 0
    assert run("convert", str(CLIP), str(pose), "--frame", "60").returncode == 0
    doc = json.loads(pose.read_text())
    actor = sp.Actor.load(CLIP)
    assert list(doc) == actor.names and all(len(v["rotation"]) == 4 for v in doc.values())
    # Frame 60 through GLB and BVH: the same joint positions as the clip's frame 60.
    binding = actor.binding
    local, shift = sp.rigs.frame_placement(binding, *binding.rig.source.frame(60))
    expected, _ = actor.forward(local, None, shift)
    again = sp.Actor.load(bvh)
    np.testing.assert_allclose(again.rest_positions(), expected, atol=1e-5)
    for args in (
        ["convert", str(CLIP), str(tmp_path / "x.obj")],
        ["convert", str(CLIP), str(glb), "--frame", "999"],
    ):
        r = run(*args)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr


def test_pose_a_bvh_actor_from_a_relative_path_and_write_every_format(tmp_path: Path) -> None:
    shutil.copy(CLIP, tmp_path / "clip.bvh")
    actor = sp.Actor.load(CLIP)
    positions = actor.rest_positions()
    s, (w, h) = 300.0, (600, 700)

    def px(name: str) -> list[float]:
        p = positions[actor.names.index(name)] - positions[0]
        return [w / 2 + s * p[0], h / 2 - s * p[1]]

    torso = ["Hips", "Chest2", "LeftShoulder", "RightShoulder", "LeftHip", "RightHip"]
    request = {
        "version": 1,
        "actor": "clip.bvh",
        "image": {"width": w, "height": h},
        "orient": [{"joint": j, "xy": px(j)} for j in torso],
        "targets": [{"joint": "LeftWrist", "xy": [px("LeftWrist")[0] - 40, px("LeftWrist")[1] - 60]}],
    }
    (tmp_path / "request.json").write_text(json.dumps(request))
    out = tmp_path / "out"
    r = run("pose", "request.json", "-o", str(out), "--format", "bvh,glb,json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert {p.name for p in out.iterdir()} == {
        "result.json", "overlay.png", "views.png", "pose.bvh", "pose.glb", "pose.json",
    }  # fmt: skip
    result = json.loads((out / "result.json").read_text())
    best = result["solutions"][0]["joints"]
    exported = read_bvh(out / "pose.bvh")
    assert exported.names == read_bvh(CLIP).names and len(exported.motion) == 1
    # The exported pose puts the wrist where result.json says.
    again = sp.Actor.load(out / "pose.bvh")
    local, shift = sp.rigs.frame_placement(again.binding, *exported.frame(0))
    wrist = again.forward(local, None, shift)[0][again.names.index("LeftWrist")]
    np.testing.assert_allclose(wrist, best["LeftWrist"]["position"], atol=1e-6)
    pose = json.loads((out / "pose.json").read_text())
    np.testing.assert_allclose(pose["LeftElbow"]["rotation"], best["LeftElbow"]["local_rotation"], atol=1e-12)
    assert pygltflib.GLTF2().load(str(out / "pose.glb")).animations[0].name == "sketchpose"
    r = run("pose", "request.json", "-o", str(out), "--format", "fbx", cwd=tmp_path)
    assert r.returncode == 2 and "unknown format 'fbx'" in r.stderr


def test_demo_writes_the_default_actor_as_glb_and_json(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    r = run("demo", "-o", str(out), "--format", "glb,json")
    assert r.returncode == 0, r.stderr
    result = json.loads((out / "result.json").read_text())
    best = result["solutions"][0]["joints"]
    capsules = sp.Actor.load(out / "pose.glb")  # the capsule bones, in the pose of solution 1
    assert capsules.names == sp.Actor.default().names and capsules.binding is not None
    # In the file's axes (reading it back turns the posed figure to face +Z again).
    in_file = Rotation.from_quat(capsules.binding.model_from_file).inv().apply(capsules.rest_positions())
    for i, name in enumerate(capsules.names):
        np.testing.assert_allclose(in_file[i], best[name]["position"], atol=1e-5, err_msg=name)
    pose = json.loads((out / "pose.json").read_text())
    assert pose["Hips"]["rotation"] == best["Hips"]["world_rotation"]
