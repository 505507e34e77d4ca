"""Joint names onto roles: the naming conventions and the hierarchy rules."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import sketchpose as sp
from sketchpose.rigs import RigError, assign_roles
from sketchpose.rigs.roles import side_and_part


@pytest.mark.parametrize(
    ("name", "side", "part"),
    [
        ("LeftForeArm", "l", "forearm"),
        ("mixamorig:RightForeArm", "r", "forearm"),
        ("CC_Base_L_Forearm", "l", "forearm"),
        ("RL_BoneRoot", None, "boneroot"),
        ("lowerarm_l", "l", "lowerarm"),
        ("UpperArm.R", "r", "upperarm"),
        ("lShldr", "l", "shldr"),
        ("rThigh", "r", "thigh"),
        ("LThumb", "l", "thumb"),
        ("lhand", "l", "hand"),
        ("Hips", None, "hips"),
        ("Neck1", None, "neck"),
        ("CC_Base_L_ForearmTwist01", "l", "forearmtwist"),
        ("foot_r", "r", "foot"),
    ],
)
def test_names_give_side_and_part(name: str, side: str | None, part: str) -> None:
    assert side_and_part(name) == (side, part)


def _roles(tree: str, mapping: dict[str, str] | None = None) -> dict[str, str]:
    """Roles of a hierarchy written ``"root child:parent ..."``, parents first."""
    pairs = [(*item.split(":"), None)[:2] for item in tree.split()]
    names = [n for n, _ in pairs]
    parents = [None if p is None else names.index(p) for _, p in pairs]
    return {names[j]: r for j, r in assign_roles(names, parents, mapping).items()}


TORSO = "Hips Chest:Hips Neck:Chest Head:Neck "


def test_mixamo_and_3dsmax_shoulders_are_told_apart_by_the_hierarchy() -> None:
    mixamo = _roles(
        TORSO + "LeftShoulder:Chest LeftArm:LeftShoulder LeftForeArm:LeftArm LeftHand:LeftForeArm "
        "RightShoulder:Chest RightArm:RightShoulder RightForeArm:RightArm RightHand:RightForeArm"
    )
    assert mixamo["LeftShoulder"] == "l_clavicle" and mixamo["LeftArm"] == "l_shoulder"
    assert mixamo["Chest"] == "chest" and mixamo["Neck"] == "neck" and mixamo["Head"] == "head"
    max3ds = _roles(
        TORSO + "LeftCollar:Chest LeftShoulder:LeftCollar LeftElbow:LeftShoulder LeftWrist:LeftElbow "
        "lhand:LeftWrist RightCollar:Chest RightShoulder:RightCollar RightElbow:RightShoulder "
        "RightWrist:RightElbow"
    )
    assert max3ds["LeftCollar"] == "l_clavicle" and max3ds["LeftShoulder"] == "l_shoulder"
    assert max3ds["LeftWrist"] == "l_wrist" and "lhand" not in max3ds


def test_twist_bones_and_extra_spine_joints() -> None:
    roles = _roles(
        "Root Hip:Root Pelvis:Hip L_Thigh:Pelvis L_Calf:L_Thigh L_Foot:L_Calf L_CalfTwist01:L_Calf "
        "R_Thigh:Pelvis R_Calf:R_Thigh R_Foot:R_Calf Waist:Hip Spine01:Waist Spine02:Spine01 "
        "L_Upperarm:Spine02 L_Forearm:L_Upperarm L_Hand:L_Forearm R_Upperarm:Spine02 "
        "R_Forearm:R_Upperarm R_Hand:R_Forearm NeckTwist01:Spine02 NeckTwist02:NeckTwist01 Head:NeckTwist02"
    )
    assert roles["Hip"] == "pelvis" and roles["Spine02"] == "chest"
    assert roles["Waist"] == roles["Spine01"] == "spine"
    assert roles["NeckTwist01"] == roles["NeckTwist02"] == "neck"
    assert roles["L_Calf"] == "l_knee" and "L_CalfTwist01" not in roles
    assert "Root" not in roles and "Pelvis" not in roles


def test_a_mapping_overrides_the_rules(tmp_path: Path) -> None:
    joints = "b0 b1:b0 b2:b1"
    assert _roles(joints) == {}
    assert _roles(joints, {"b0": "pelvis", "b2": "head"}) == {"b0": "pelvis", "b2": "head"}
    with pytest.raises(RigError, match="unknown role 'elbow'"):
        _roles(joints, {"b1": "elbow"})
    with pytest.raises(RigError, match="lacks"):
        _roles(joints, {"nope": "head"})
    bad = tmp_path / "m.json"
    bad.write_text("[1, 2]")
    with pytest.raises(RigError, match="JSON object"):
        sp.rigs.read_mapping(bad)
    good = tmp_path / "roles.json"
    good.write_text(json.dumps({"b2": "head"}))
    assert sp.rigs.read_mapping(good) == {"b2": "head"}


def test_the_default_actor_names_map_onto_its_roles(actor: sp.Actor) -> None:
    roles = {actor.names[j]: r for j, r in assign_roles(actor.names, actor.parents).items()}
    # fmt: off
    assert roles == {
        "Hips": "pelvis", "Spine": "spine", "Spine1": "chest", "Neck": "neck", "Head": "head",
        "LeftShoulder": "l_clavicle", "LeftArm": "l_shoulder", "LeftForeArm": "l_elbow",
        "LeftHand": "l_wrist", "RightShoulder": "r_clavicle", "RightArm": "r_shoulder",
        "RightForeArm": "r_elbow", "RightHand": "r_wrist",
        "LeftUpLeg": "l_hip", "LeftLeg": "l_knee", "LeftFoot": "l_ankle", "LeftToeBase": "l_toe",
        "RightUpLeg": "r_hip", "RightLeg": "r_knee", "RightFoot": "r_ankle", "RightToeBase": "r_toe",
    }
    # fmt: on
