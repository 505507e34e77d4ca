"""A rig's roles mapped by hand through the server, as the page's mapping step does it:
``POST /api/rigs/joints`` lists the joints of a rig whose roles are not all found, and
``POST /api/actors`` with ``roles`` (the JSON ``--roles`` reads) makes it an actor; a map
that does not fit the rig is one line naming the field ``roles``."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from support.humanoid import HUMANOID, SEATED, humanoid_bvh, unnamed, z_up

import sketchpose as sp
from sketchpose.rigs.roles import REQUIRED_ROLES, assign_roles
from sketchpose.server import create_app

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # starlette's note about httpx versions
    from fastapi.testclient import TestClient

SEATED_UNNAMED, RENAMED = unnamed(SEATED)
RIG = ("seated.bvh", humanoid_bvh(joints=SEATED_UNNAMED).encode())


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


def _named_roles() -> dict[str, str]:
    """The roles of the named humanoid's joints, as the rules read its names."""
    names = list(HUMANOID)
    parents = [None if p is None else names.index(p) for p, _ in HUMANOID.values()]
    return {names[j]: role for j, role in assign_roles(names, parents).items()}


MAP = {RENAMED[name]: role for name, role in _named_roles().items()}
"""The seated rig's map: each joint given the role its named twin has."""


def _one_line_error(r: Any, *words: str) -> dict:
    assert r.status_code == 400, r.text
    error = r.json()["error"]
    assert error["field"] == "roles" and "\n" not in error["message"]
    for w in words:
        assert w in error["message"], (w, error["message"])
    return error


def test_the_seated_rig_is_refused_without_a_map(client: TestClient) -> None:
    r = client.post("/api/actors", files={"file": RIG})
    _one_line_error(r, "no joint for the roles", "pelvis")


def test_its_joints_are_listed_for_mapping(client: TestClient) -> None:
    r = client.post("/api/rigs/joints", files={"file": RIG})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["names"] == list(SEATED_UNNAMED)
    names = body["names"]
    expected_parents = [None if p is None else names.index(p) for p, _ in SEATED_UNNAMED.values()]
    assert body["parents"] == expected_parents
    # Rest positions are the offsets summed down the tree (the file's unit, cm), with the
    # frame's rotations of 0.5 degrees at most: within a few mm of the straight sum.
    summed: dict[str, np.ndarray] = {}
    for name, (parent, offset) in SEATED_UNNAMED.items():
        summed[name] = np.add(offset, summed[parent] if parent else 0.0)
    for name, p in zip(names, body["positions"], strict=True):
        assert np.linalg.norm(np.subtract(p, summed[name])) < 3.0, name
    assert {"pelvis", "l_hip", "r_knee"} <= set(body["missing"]) <= set(REQUIRED_ROLES)
    assert set(body["roles"]) <= set(names)
    # Without its roles, which way is up is not known.
    assert body["model_from_file"] is None


def test_a_z_up_rig_is_listed_with_its_turn_to_y_up(client: TestClient) -> None:
    r = client.post(
        "/api/rigs/joints", files={"file": ("zup.bvh", humanoid_bvh(joints=z_up(HUMANOID)).encode())}
    )
    assert r.status_code == 200, r.text
    body = r.json()
    turned = Rotation.from_quat(body["model_from_file"]).apply(body["positions"])
    # Turned, the rig stands as the Y-up humanoid it was made from (offsets summed, cm).
    summed: dict[str, np.ndarray] = {}
    for name, (parent, offset) in HUMANOID.items():
        summed[name] = np.add(offset, summed[parent] if parent else 0.0)
    for name, p in zip(body["names"], turned, strict=True):
        assert np.linalg.norm(p - summed[name]) < 3.0, name


def test_a_map_makes_it_an_actor_with_those_roles(client: TestClient) -> None:
    r = client.post("/api/actors", files={"file": RIG}, data={"roles": json.dumps(MAP)})
    assert r.status_code == 201, r.text
    marks_as = r.json()["actor"]["marks_as"]
    # The page's marks on the default actor's joints name the mapped joints.
    for bone in ("Hips", "LeftForeArm", "RightHand", "LeftLeg", "RightFoot", "Head"):
        assert marks_as[bone] == RENAMED[bone], bone


def test_the_cli_reads_the_same_map(client: TestClient, tmp_path: Path) -> None:
    rig = tmp_path / "seated.bvh"
    rig.write_bytes(RIG[1])
    (tmp_path / "map.json").write_text(json.dumps(MAP))
    by_file = sp.Actor.load(str(rig), roles=str(tmp_path / "map.json"))
    page = client.post("/api/actors", files={"file": RIG}, data={"roles": json.dumps(MAP)}).json()["actor"]
    assert [j["name"] for j in page["joints"]] == by_file.names
    assert by_file.binding.roles == MAP


@pytest.mark.parametrize(
    ("roles", "words"),
    [
        ({**MAP, "hip_bone": "pelvis"}, ["unknown joint 'hip_bone'", "lacks"]),
        ({**MAP, RENAMED["Head"]: "skull"}, ["unknown role 'skull'"]),
        ('{"j0": "pelvis"', ["not valid JSON"]),
        ('["j0"]', ["JSON object of joint name -> role"]),
        ('{"j0": 1}', ["JSON object of joint name -> role"]),
    ],
    ids=["unknown-joint", "unknown-role", "not-json", "not-an-object", "not-a-string"],
)
def test_a_map_that_does_not_fit_is_one_line_naming_roles(
    client: TestClient, roles: Any, words: list[str]
) -> None:
    text = roles if isinstance(roles, str) else json.dumps(roles)
    error = _one_line_error(client.post("/api/actors", files={"file": RIG}, data={"roles": text}), *words)
    assert "/tmp" not in error["message"]


def test_a_map_for_a_rig_found_by_shape_overrides_it(client: TestClient) -> None:
    """CesiumMan-like: an unnamed standing humanoid is found by shape; a map that swaps the
    arms' sides is taken as given (the user's word over the rules')."""
    standing, renamed = unnamed(HUMANOID)
    rig = ("standing.bvh", humanoid_bvh(joints=standing).encode())
    found = client.post("/api/rigs/joints", files={"file": rig}).json()
    assert found["missing"] == []
    swapped = {
        j: r.replace("l_", "x_").replace("r_", "l_").replace("x_", "r_") for j, r in found["roles"].items()
    }
    r = client.post("/api/actors", files={"file": rig}, data={"roles": json.dumps(swapped)})
    assert r.status_code == 201, r.text
    marks_as = r.json()["actor"]["marks_as"]
    default = client.post("/api/actors", files={"file": rig}).json()["actor"]["marks_as"]
    assert marks_as["LeftHand"] == default["RightHand"] and marks_as["RightFoot"] == default["LeftFoot"]
    assert renamed["Hips"] == marks_as["Hips"]


def test_sketchpose_pose_takes_the_map_the_page_downloads(tmp_path: Path) -> None:
    (tmp_path / "seated.bvh").write_bytes(RIG[1])
    (tmp_path / "seated.roles.json").write_text(json.dumps(MAP))
    named = sp.Actor.load(str(tmp_path / "seated.bvh"), roles=MAP)
    p = named.rest_positions()
    rest = dict(zip(named.names, p, strict=True))
    # The rest pose seen from the front, its height and arm span inside 600 px.
    scale = 600.0 / float(max(np.ptp(p[:, 0]), np.ptp(p[:, 1])))

    def px(bone: str) -> list[float]:
        x, y, _ = rest[RENAMED[bone]]
        return [500.0 + scale * float(x), 800.0 - scale * float(y - p[:, 1].min())]

    orient = ["Hips", "LeftUpLeg", "RightUpLeg", "LeftArm", "RightArm", "Neck"]
    request = {
        "version": 1,
        "actor": "seated.bvh",
        "image": {"width": 1000, "height": 1000},
        "camera": {"model": "weak-perspective"},
        "orient": [{"joint": RENAMED[b], "xy": px(b)} for b in orient],
        "targets": [{"joint": RENAMED["LeftHand"], "xy": px("LeftHand")}],
    }
    (tmp_path / "request.json").write_text(json.dumps(request))
    run = [
        sys.executable,
        "-m",
        "sketchpose",
        "pose",
        str(tmp_path / "request.json"),
        "-o",
        str(tmp_path / "out"),
    ]
    refused = subprocess.run(run, capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and "no joint for the roles" in refused.stderr, refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    posed = subprocess.run(
        [*run, "--roles", str(tmp_path / "seated.roles.json")], capture_output=True, text=True, timeout=120
    )
    assert posed.returncode == 0, posed.stderr
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["limbs"][0]["target"] == RENAMED["LeftHand"]
    assert result["limbs"][0]["solutions"][0]["error_px"] < 1.0
