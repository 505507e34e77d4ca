"""The JSON API (`sketchpose.server`): answers, the error contract, uploads and the headers."""

from __future__ import annotations

import asyncio
import copy
import io
import json
import logging
import re
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from support.responses import check_response
from support.servers import serve_in_thread

import sketchpose as sp
from sketchpose.server import DEFAULT_MAX_UPLOAD_BYTES, create_app, exports, routes

RIGS = Path(__file__).resolve().parents[2] / "testdata" / "rigs"

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # starlette's note about httpx versions
    from fastapi.testclient import TestClient


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


@pytest.fixture
def request_json(demo_json: dict) -> dict:
    req = copy.deepcopy(demo_json)
    req["image"].pop("path")
    return req


def _error(response: Any, status: int, *words: str) -> dict:
    """Checks the error contract: the status, {"error": {"type", "message"}}, and that the
    message names the problem (each of ``words`` appears in it)."""
    assert response.status_code == status, response.text
    body = response.json()
    assert set(body) == {"error"}
    error = body["error"]
    assert isinstance(error["type"], str) and error["type"]
    assert isinstance(error["message"], str) and "\n" not in error["message"]
    for w in words:
        assert w in error["message"], (w, error["message"])
    return error


def test_health_and_openapi(client: TestClient) -> None:
    assert client.get("/api/health").json() == {"status": "ok", "version": sp.__version__}
    spec = client.get("/api/openapi.json").json()
    assert {"/api/pose", "/api/actors", "/api/actors/default", "/api/health"} <= set(spec["paths"])
    body = spec["paths"]["/api/pose"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    request = spec["components"]["schemas"][body["$ref"].rsplit("/", 1)[1]]
    assert {"version", "image", "orient"} <= set(request["required"])
    # The answer's schema is the response models': it names what a response must hold.
    answer = spec["paths"]["/api/pose"]["post"]["responses"]["200"]["content"]["application/json"]["schema"]
    assert set(answer) == {"$ref"}, answer
    response = spec["components"]["schemas"][answer["$ref"].rsplit("/", 1)[1]]
    assert set(response["required"]) == {
        "version",
        "rank_by",
        "orientation",
        "proportions",
        "solutions",
        "limbs",
    }
    assert "limb_poses" in response["properties"]
    for ref in re.findall(r'"\$ref": "#/components/schemas/(\w+)"', json.dumps(spec)):
        assert ref in spec["components"]["schemas"], ref


def test_default_actor_matches_the_package(client: TestClient, actor: sp.Actor) -> None:
    body = client.get("/api/actors/default").json()
    assert [j["name"] for j in body["joints"]] == actor.names
    assert body["chains"]["LeftHand"] == {"chain": ["LeftArm", "LeftForeArm"], "via": ["LeftForeArm"]}
    assert "Hips" not in body["chains"]  # the root cannot be a target


def test_pose_answers_the_request(client: TestClient, request_json: dict, actor: sp.Actor) -> None:
    r = client.post("/api/pose", json=request_json)
    assert r.status_code == 200
    body = r.json()
    check_response(body, request=sp.parse_request(request_json))
    # Independent check of the reported fit: reproject every marked joint through P.
    P = np.asarray(body["orientation"]["camera"]["P"])
    marks = [(v["joint"], v["xy"]) for t in request_json["targets"] for v in [t, *t["via"]]]
    for s in body["solutions"]:
        worst = 0.0
        for joint, xy in marks:
            h = P @ np.append(s["joints"][joint]["position"], 1.0)
            worst = max(worst, float(np.hypot(*(h[:2] / h[2] - xy))))
        assert worst == pytest.approx(s["error_px"], abs=1e-6)


def test_limb_poses_rebuild_every_solution(client: TestClient, request_json: dict, actor: sp.Actor) -> None:
    body = client.post("/api/pose?limb_poses=true", json=request_json).json()
    first = body["solutions"][0]["joints"]
    for s in body["solutions"]:
        locals_ = [first[n]["local_rotation"] for n in actor.names]
        for i, limb in enumerate(body["limbs"]):
            for joint, q in body["limb_poses"][i][s["limbs"][limb["target"]] - 1].items():
                locals_[actor.index(joint)] = q
        # The JSON root rotation is in the world; forward() wants it in the model frame.
        locals_[0] = [0.0, 0.0, 0.0, 1.0]
        root = first[actor.names[0]]
        # The pose is of the bones a drawing scaled.
        drawn = actor.with_bone_scales(body["proportions"]["bone_scales"])
        positions, _ = drawn.forward(locals_, root["world_rotation"], np.asarray(root["position"]))
        # forward() places the root at R*offset + t; shift so the root sits where the JSON says.
        positions = positions - positions[0] + np.asarray(root["position"])
        expected = np.asarray([s["joints"][n]["position"] for n in actor.names])
        assert np.allclose(positions, expected, atol=1e-9), s["rank"]


def test_view_1_poses_in_the_alternative(client: TestClient, request_json: dict) -> None:
    v0 = client.post("/api/pose", json=request_json).json()["orientation"]
    v1 = client.post("/api/pose?view=1", json=request_json).json()["orientation"]
    assert v1["root"] == v0["alternatives"][0]["root"]
    assert v1["alternatives"][0]["root"] == v0["root"]
    _error(client.post("/api/pose?view=7", json=request_json), 400, "view", "no view 7")
    _error(client.post("/api/pose?view=-1", json=request_json), 400, "view", "must be an integer")
    _error(client.post("/api/pose?limb_poses=maybe", json=request_json), 400, "limb_poses")
    _error(client.post("/api/pose?viw=1", json=request_json), 400, "viw", "unknown query parameter")


def test_image_path_is_never_read(client: TestClient, request_json: dict) -> None:
    request_json["image"]["path"] = "/etc/shadow"
    assert client.post("/api/pose", json=request_json).status_code == 200


def _bad(req: dict, path: str, value: Any) -> dict:
    out = copy.deepcopy(req)
    *parents, last = path.split(".")
    node = out
    for p in parents:
        node = node[int(p)] if p.isdigit() else node[p]
    if value is _DELETE:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return out


_DELETE = object()

BAD_REQUESTS = [
    ("version", 2, "version"),
    ("version", _DELETE, "version"),
    ("image", _DELETE, "image"),
    ("image.width", 0, "image.width"),
    ("image.width", 216.5, "image.width"),
    ("camera.model", "fisheye", "camera.model"),
    ("camera.focal_px", 800, "camera.focal_px"),
    ("camera.fov", 1, "camera.fov"),
    ("solutions", 40, "solutions"),
    ("method", "magic", "method"),
    ("proportions", "cartoon", "proportions"),
    ("orient.2.xy", [400, 10], "orient[2].xy"),
    ("orient.2.xy", [300, 10, 4], "orient[2].xy"),
    ("orient.2.xy", [1, "10"], "orient[2].xy[1]"),
    ("orient.3.joint", "Hips", "orient[3].joint"),
    ("orient.5.joint", "Tail", "orient[5].joint"),
    ("orient.5.joint", "LeftHand", "orient[5].joint"),
    ("targets.1.joint", "RightHand", "targets[1].joint"),
    ("targets.0.via.0.joint", "RightHand", "targets[0].via[0].joint"),
    ("targets.0.via.0.joint", "LeftLeg", "targets[0].via[0].joint"),
    ("targets.2.via.0.xy", [45, 713], "targets[2].via[0].xy"),
    ("actor", "../../etc/passwd", "actor"),
    ("targets.0.pole", {"xy": [30, 100]}, "targets[0].pole"),
    ("targets.0", {"joint": "Head", "xy": [110, 150], "pole": {"xy": [120, 140]}}, "targets[0].pole"),
]


@pytest.mark.parametrize(
    ("path", "value", "field"), BAD_REQUESTS, ids=[b[0] + "=" + repr(b[1]) for b in BAD_REQUESTS]
)
def test_bad_request_is_a_4xx_naming_the_field(
    client: TestClient, request_json: dict, path: str, value: Any, field: str
) -> None:
    error = _error(client.post("/api/pose", json=_bad(request_json, path, value)), 400)
    assert error["message"].startswith(field), error["message"]
    assert error["field"] == field


def test_too_few_marks(client: TestClient, request_json: dict) -> None:
    request_json["orient"] = request_json["orient"][:3]
    _error(client.post("/api/pose", json=request_json), 400, "orient", "at least 5")


@pytest.mark.parametrize(
    ("body", "words"),
    [
        (b"{", ["request", "malformed JSON"]),
        (b"[1, 2]", ["request", "must be a JSON object"]),
        (b'{"version": 1, "version": 1}', ["twice"]),
        (b"\xff\xfe", ["UTF-8"]),
        (b'{"version": 1, "image": {"width": NaN, "height": 1}}', ["NaN"]),
        (b"", ["request"]),
    ],
)
def test_malformed_bodies(client: TestClient, body: bytes, words: list[str]) -> None:
    _error(client.post("/api/pose", content=body, headers={"content-type": "application/json"}), 400, *words)


def test_wrong_content_type_and_method(client: TestClient, request_json: dict) -> None:
    r = client.post("/api/pose", content=json.dumps(request_json), headers={"content-type": "text/plain"})
    _error(r, 415, "application/json")
    _error(client.get("/api/pose"), 405)
    _error(client.get("/api/nothing-here"), 404, "/api/nothing-here")


def test_oversized_bodies_are_refused(request_json: dict) -> None:
    small = TestClient(create_app(max_upload_bytes=4096))
    big = json.dumps({**request_json, "pad": "x" * 10_000})
    _error(small.post("/api/pose", content=big, headers={"content-type": "application/json"}), 413, "limit")

    def chunks() -> Iterator[bytes]:  # no Content-Length: counted while streaming
        for _ in range(10):
            yield b" " * 1000

    _error(small.post("/api/pose", content=chunks(), headers={"content-type": "application/json"}), 413)
    rig = io.BytesIO(b"HIERARCHY\n" + b"x" * 10_000)
    _error(small.post("/api/actors", files={"file": ("big.bvh", rig)}), 413, "limit")


def test_default_upload_cap_is_50_mib() -> None:
    assert DEFAULT_MAX_UPLOAD_BYTES == 50 * 2**20
    client = TestClient(create_app())
    too_big = io.BytesIO(b"glTF" + bytes(DEFAULT_MAX_UPLOAD_BYTES))
    _error(client.post("/api/actors", files={"file": ("huge.glb", too_big)}), 413, "50 MiB")


@pytest.mark.parametrize(
    ("name", "content", "status", "words"),
    [
        ("notes.txt", b"HIERARCHY", 415, ["notes.txt", ".bvh"]),
        ("picture.png", b"\x89PNG\r\n", 415, ["picture.png", "not a rig file"]),
        ("broken.bvh", b"\x00\x01garbage", 415, ["broken.bvh", "HIERARCHY"]),
        ("broken.glb", b"PK\x03\x04", 415, ["broken.glb", "glTF"]),
        ("broken.gltf", b"<html>", 415, ["broken.gltf", "JSON"]),
        ("empty.bvh", b"", 415, ["empty.bvh"]),
    ],
)
def test_wrongly_typed_uploads(
    client: TestClient, name: str, content: bytes, status: int, words: list[str]
) -> None:
    error = _error(client.post("/api/actors", files={"file": (name, content)}), status, *words)
    assert error["field"] == "file"


def test_a_broken_rig_that_looks_right_is_named_by_the_upload(client: TestClient) -> None:
    # It passes the type check (it starts with HIERARCHY) and fails in Actor.load: a 400 that
    # names the upload by its own name, never the server's private temporary path.
    bvh = b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n}\n"
    error = _error(client.post("/api/actors", files={"file": ("walk.bvh", bvh)}), 400, "walk.bvh")
    assert "/tmp" not in error["message"] and "sketchpose-upload" not in error["message"]
    assert error["field"] == "file"


def test_an_uploaded_rig_is_posed_by_its_own_joint_names(client: TestClient) -> None:
    rig = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"
    r = client.post("/api/actors", files={"file": (rig.name, rig.read_bytes())})
    assert r.status_code == 201, r.text
    upload = r.json()
    assert upload["id"].startswith("upload-")
    rest = {j["name"]: np.array(j["rest_position"]) for j in upload["actor"]["joints"]}

    # Marks at the rig's rest pose seen from the front (300 px/m, principal at the centre).
    def px(name: str) -> list[float]:
        x, y, _ = rest[name]
        return [320.0 + 300.0 * x, 400.0 - 300.0 * y]

    orient = ["Hips", "LeftHip", "RightHip", "LeftShoulder", "RightShoulder", "Neck"]
    req = {
        "version": 1,
        "actor": upload["id"],
        "image": {"width": 640, "height": 800},
        "camera": {"model": "weak-perspective"},
        "orient": [{"joint": j, "xy": px(j)} for j in orient],
        "targets": [
            {
                "joint": "LeftWrist",
                "xy": px("LeftWrist"),
                "via": [{"joint": "LeftElbow", "xy": px("LeftElbow")}],
            }
        ],
    }
    r = client.post("/api/pose", json=req)
    assert r.status_code == 200, r.text
    body = r.json()
    P = np.array(body["orientation"]["camera"]["P"])
    best = body["solutions"][0]
    for name in ("LeftWrist", "LeftElbow"):
        h = P @ np.append(best["joints"][name]["position"], 1.0)
        assert np.linalg.norm(h[:2] / h[2] - px(name)) < 1.0, name


def test_marks_on_the_default_actors_joints_name_a_rigs_joints_by_role(
    client: TestClient, actor: sp.Actor
) -> None:
    default = client.get("/api/actors/default").json()["marks_as"]
    assert default == {n: n for n in actor.names}
    rig = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"
    marks_as = client.post("/api/actors", files={"file": (rig.name, rig.read_bytes())}).json()["actor"][
        "marks_as"
    ]
    # The CMU clip names its joints by what they are; where two share a role (lowerneck,
    # Neck) the mark goes to the one nearer the root, where the neck meets the chest.
    expected = {
        "Hips": "Hips",
        "LeftArm": "LeftShoulder",
        "LeftForeArm": "LeftElbow",
        "LeftHand": "LeftWrist",
        "RightUpLeg": "RightHip",
        "RightLeg": "RightKnee",
        "RightFoot": "RightAnkle",
        "Neck": "lowerneck",
        "Head": "Head",
    }
    assert {k: marks_as[k] for k in expected} == expected


def test_an_uploaded_glb_names_its_node_for_each_joint(client: TestClient) -> None:
    """The page poses the file's own mesh by these: each joint's node in the file (named as
    the joint), and the file's axes and unit; a BVH rig has no nodes."""
    import pygltflib

    rig = RIGS / "RobotExpressive.glb"
    actor = client.post("/api/actors", files={"file": (rig.name, rig.read_bytes())}).json()["actor"]
    nodes = pygltflib.GLTF2.load(str(rig)).nodes
    assert [nodes[n].name for n in actor["gltf"]["nodes"]] == [j["name"] for j in actor["joints"]]
    assert actor["gltf"]["unit_m"] == 1.0
    assert abs(np.linalg.norm(actor["gltf"]["model_from_file"]) - 1) < 1e-12
    bvh = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"
    assert (
        "gltf" not in client.post("/api/actors", files={"file": (bvh.name, bvh.read_bytes())}).json()["actor"]
    )


def test_an_uploaded_rig_exports_in_its_own_layout(client: TestClient, tmp_path: Path) -> None:
    rig = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"
    upload = client.post("/api/actors", files={"file": (rig.name, rig.read_bytes())}).json()
    joints_json = upload["actor"]["joints"]
    rest = {j["name"]: np.array(j["rest_position"]) for j in joints_json}
    local = {j["name"]: Rotation.from_quat(j["rest_rotation"]) for j in joints_json}
    world: dict[str, Rotation] = {}
    for j in joints_json:  # parents first
        parent = j["parent"]
        world[j["name"]] = local[j["name"]] if parent is None else world[parent] * local[j["name"]]
    # The rest pose with the left elbow turned a quarter turn about its own x.
    quarter = Rotation.from_rotvec([np.pi / 2, 0, 0])
    poses = {
        n: {"local_rotation": q.as_quat().tolist(), "position": rest[n].tolist()} for n, q in local.items()
    }
    poses["LeftElbow"]["local_rotation"] = (local["LeftElbow"] * quarter).as_quat().tolist()
    root = joints_json[0]["name"]
    poses[root]["world_rotation"] = world[root].as_quat().tolist()
    doc = {"format": "sketchpose-pose", "version": 1, "actor": upload["id"], "joints": poses}
    r = client.post("/api/export?format=bvh", json=doc)
    assert r.status_code == 200, r.text

    def layout(text: str) -> list[list[str]]:
        head = text.split("MOTION")[0]
        return [
            line.split()
            for line in head.splitlines()
            if line.split()[:1] in (["ROOT"], ["JOINT"], ["CHANNELS"])
        ]

    assert layout(r.text) == layout(rig.read_text())  # the clip's own hierarchy and channels
    back = _read_back(tmp_path, "pose.bvh", r.content)
    # Every joint above and beside the elbow stays at rest; the forearm turns with it.
    for name in ("Hips", "LeftShoulder", "LeftElbow", "RightWrist"):
        assert np.linalg.norm(back[name] - rest[name]) < 1e-9, name
    elbow = world["LeftElbow"]
    expected = rest["LeftElbow"] + (elbow * quarter * elbow.inv()).apply(
        rest["LeftWrist"] - rest["LeftElbow"]
    )
    assert np.linalg.norm(expected - rest["LeftWrist"]) > 0.05  # the turn moves the wrist
    assert np.linalg.norm(back["LeftWrist"] - expected) < 1e-9


# ------------------------------------------------------------------ defects


def _post_pose(client: TestClient, request_json: dict) -> Any:
    return client.post("/api/pose", json=request_json)


def _upload_rig(client: TestClient, _: dict) -> Any:
    rig = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"
    return client.post("/api/actors", files={"file": (rig.name, rig.read_bytes())})


def _get_default_actor(client: TestClient, _: dict) -> Any:
    return client.get("/api/actors/default")


# Where a defect is forced (the module attribute replaced), and the request that reaches it.
DEFECT_SITES = [
    ("sketchpose.server.routes.pose", _post_pose),
    ("sketchpose.api.Actor.load", _upload_rig),
    ("sketchpose.api.Actor.chain", _get_default_actor),
]


def _internal_error(response: Any) -> str:
    """Checks the 500 contract and returns the request id."""
    assert response.status_code == 500, response.text
    error = response.json()["error"]
    assert error["type"] == "InternalError"
    assert re.fullmatch(r"[0-9a-f]{16}", error["request_id"])
    assert error["message"] == f"internal error (request id {error['request_id']})"
    assert "field" not in error  # not the user's input
    assert "default-src 'self'" in response.headers["content-security-policy"]
    return error["request_id"]


@pytest.mark.parametrize("defect", [ValueError("boom"), ZeroDivisionError("division by zero")], ids=repr)
@pytest.mark.parametrize(("site", "send"), DEFECT_SITES, ids=[s[0].rsplit(".", 1)[1] for s in DEFECT_SITES])
def test_a_defect_is_a_500_with_a_request_id_never_bad_input(
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
    request_json: dict,
    site: str,
    send: Any,
    defect: Exception,
) -> None:
    # A plain ValueError is what NumPy and SciPy raise: it must not read as a 400.
    def fail(*args: Any, **kwargs: Any) -> None:
        raise defect

    monkeypatch.setattr(site, fail)
    with caplog.at_level("ERROR", logger="sketchpose.server"):
        request_id = _internal_error(send(TestClient(create_app()), request_json))
    [record] = [r for r in caplog.records if request_id in r.getMessage()]
    assert record.exc_info is not None and record.exc_info[1] is defect  # the traceback, logged


def test_over_uvicorn_a_defect_is_answered_and_logged_once(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture, request_json: dict
) -> None:
    """Starlette re-raises a defect after answering it; uvicorn must not log it again
    (without the request id) nor drop the connection."""

    def fail(*args: Any, **kwargs: Any) -> None:
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr("sketchpose.server.routes.pose", fail)
    uvicorn_errors: list[logging.LogRecord] = []
    handler = logging.Handler()
    handler.emit = uvicorn_errors.append  # type: ignore[method-assign]
    with caplog.at_level("ERROR", logger="sketchpose.server"), serve_in_thread() as url:
        logging.getLogger("uvicorn.error").addHandler(handler)
        try:
            with httpx.Client(base_url=url) as http:
                request_id = _internal_error(http.post("/api/pose", json=request_json))
                assert http.get("/api/health").status_code == 200  # the same connection goes on
        finally:
            logging.getLogger("uvicorn.error").removeHandler(handler)
    assert [r.levelname for r in uvicorn_errors] == []
    assert sum(request_id in r.getMessage() for r in caplog.records) == 1


def _on_the_event_loop() -> bool:
    try:
        asyncio.get_running_loop()
    except RuntimeError:  # a worker thread of the pool has no running loop
        return False
    return True


def _export_pose(client: TestClient, request_json: dict) -> Any:
    joints = client.post("/api/pose", json=request_json).json()["solutions"][0]["joints"]
    doc = {"format": "sketchpose-pose", "version": 1, "actor": "default", "joints": joints}
    return client.post("/api/export?format=bvh", json=doc)


@pytest.mark.parametrize(
    ("owner", "name", "send", "on_loop"),
    [
        # a solve off the loop: under load, /api/health waited 139 ms (p50) behind the poses on
        # it and 13 ms beside them (tests/benchmarks, the hostile load)
        pytest.param(routes, "pose", _post_pose, False, id="pose"),
        pytest.param(sp.Actor, "load", _upload_rig, False, id="upload"),  # parsing a file
        pytest.param(exports, "export_bvh", _export_pose, False, id="export"),  # writing one
    ],
)
def test_poses_files_and_exports_are_worked_in_the_pool_off_the_event_loop(
    monkeypatch: pytest.MonkeyPatch, request_json: dict, owner: Any, name: str, send: Any, on_loop: bool
) -> None:
    original = getattr(owner, name)
    seen: list[bool] = []

    def recording(*args: Any, **kwargs: Any) -> Any:
        seen.append(_on_the_event_loop())
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, recording)
    r = send(TestClient(create_app()), request_json)
    assert r.status_code in (200, 201), r.text
    assert seen == [on_loop]


def test_missing_upload_field(client: TestClient) -> None:
    _error(client.post("/api/actors"), 422, "file")


def test_security_headers_and_nothing_remote(client: TestClient) -> None:
    for path in ("/", "/api/health", "/api/nothing"):
        csp = client.get(path).headers["content-security-policy"]
        assert "default-src 'self'" in csp and "script-src 'self'" in csp
        assert "http" not in csp  # no remote origin is allowed
    assert client.get("/docs").status_code == 404  # the interactive docs would load a CDN script


def test_webapp_is_served_and_local(client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200
    if "not built" in page.text:
        pytest.skip("the web app is not built into this install (make install builds it)")
    sources = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    assert any(src.endswith(".js") for src in sources)
    for src in sources:
        assert not src.startswith(("http:", "https:", "//")), src
        if not src.startswith("data:"):
            assert client.get("/" + src.lstrip("./")).status_code == 200, src


def test_demo_picture(client: TestClient) -> None:
    demo = client.get("/api/demo").json()
    png = client.get(demo["image"])
    assert png.headers["content-type"] == "image/png" and png.content[:4] == b"\x89PNG"
    assert demo["request"]["image"]["width"] == 216


def test_without_the_built_page(tmp_path: Any) -> None:
    client = TestClient(create_app(webapp_dir=tmp_path))
    page = client.get("/")
    assert page.status_code == 200 and "make install" in page.text
    assert "PoseRequest" in client.get("/api/openapi.json").json()["components"]["schemas"]


_JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    path=st.sampled_from([b[0] for b in BAD_REQUESTS] + ["orient.0", "targets.0.via", "image"]), value=_JSON
)
def test_no_input_gives_a_500(client: TestClient, request_json: dict, path: str, value: Any) -> None:
    """Any JSON value anywhere in a request gives a pose or a 4xx naming the problem."""
    r = client.post("/api/pose", json=_bad(request_json, path, value))
    assert r.status_code in (200, 400), r.text
    if r.status_code == 400:
        assert r.json()["error"]["message"]


# ------------------------------------------------------------------ export


def _pose_document(client: TestClient, demo_json: dict, proportions: str) -> dict:
    """The page's "Export pose" document for the demo's best solution (its joints are the
    v1 response's, and a drawing's bone factors)."""
    req = copy.deepcopy(demo_json)
    req["image"].pop("path")
    req["proportions"] = proportions
    body = client.post("/api/pose", json=req).json()
    return {
        "format": "sketchpose-pose",
        "version": 1,
        "actor": "default",
        "bone_scales": body["proportions"]["bone_scales"],
        "joints": body["solutions"][0]["joints"],
    }


@pytest.fixture(scope="module")
def posed_demo(client: TestClient, demo_json: dict) -> dict:
    return _pose_document(client, demo_json, "actor")


@pytest.fixture(scope="module")
def drawn_demo(client: TestClient, demo_json: dict) -> dict:
    doc = _pose_document(client, demo_json, "drawing")
    assert doc["bone_scales"], "the demo's drawing scales some bones"
    return doc


def _read_back(tmp_path: Path, name: str, content: bytes) -> dict[str, np.ndarray]:
    """Joint positions of an exported file's first frame, read as a rig file."""
    from sketchpose.rigs import frame_placement

    path = tmp_path / name
    path.write_bytes(content)
    again = sp.Actor.load(path)
    binding = again.binding
    assert binding is not None
    if binding.rig.kind == "bvh":
        local, shift = frame_placement(binding, *binding.rig.source.frame(0))
        positions, _ = again.forward(local, None, shift)
    else:
        # A posed GLB's nodes hold the pose; it may read back with other detected axes.
        positions = Rotation.from_quat(binding.model_from_file).inv().apply(again.rest_positions())
    return dict(zip(again.names, positions, strict=True))


@pytest.mark.parametrize("proportions", ["actor", "drawing"])
@pytest.mark.parametrize("fmt", ["bvh", "glb"])
def test_an_exported_pose_reads_back_at_the_solved_positions(
    client: TestClient, posed_demo: dict, drawn_demo: dict, tmp_path: Path, fmt: str, proportions: str
) -> None:
    # A drawing's file carries its scaled bones (the BVH's offsets, the GLB's nodes).
    doc = posed_demo if proportions == "actor" else drawn_demo
    r = client.post(f"/api/export?format={fmt}", json=doc)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == f'attachment; filename="pose.{fmt}"'
    back = _read_back(tmp_path, f"pose.{fmt}", r.content)
    # The file's own reader and forward kinematics against the solver's world positions.
    tolerance = 1e-6 if fmt == "bvh" else 2e-5  # GLB stores float32
    for name, joint in doc["joints"].items():
        assert np.linalg.norm(back[name] - np.array(joint["position"])) < tolerance, name


def test_an_exported_json_pose_has_every_joint(client: TestClient, posed_demo: dict, actor: sp.Actor) -> None:
    r = client.post("/api/export?format=json", json=posed_demo)
    assert r.status_code == 200, r.text
    body = r.json()
    assert list(body) == actor.names
    np.testing.assert_allclose(
        body["Hips"]["rotation"], posed_demo["joints"]["Hips"]["world_rotation"], atol=1e-12
    )
    np.testing.assert_allclose(
        body["LeftLeg"]["rotation"], posed_demo["joints"]["LeftLeg"]["local_rotation"], atol=1e-12
    )


@pytest.mark.parametrize(
    ("edit", "status", "words"),
    [
        (lambda d: d["joints"].pop("LeftArm"), 400, ["joints.LeftArm", "missing"]),
        (
            lambda d: d.update(bone_scales={"LeftForeArn": 1.1}),
            400,
            ["bone_scales.LeftForeArn", "LeftForeArm"],
        ),
        (lambda d: d.update(bone_scales={"LeftForeArm": 3.0}), 400, ["bone_scales.LeftForeArm", "0.6, 1.4"]),
        (lambda d: d.update(bone_scales=[1.0]), 400, ["bone_scales", "object"]),
        (
            lambda d: d["joints"]["Hips"].update(position=[0, "up", 1]),
            400,
            ["joints.Hips.position", "3 finite"],
        ),
        (
            lambda d: d["joints"]["LeftLeg"].update(local_rotation=[0, 0, 0, 0]),
            400,
            ["joints.LeftLeg", "zero"],
        ),
        (
            lambda d: d["joints"]["Neck"].update(local_rotation=[1e400, 0, 0, 1]),
            400,
            ["joints.Neck", "finite"],
        ),
        (lambda d: d.update(actor="upload-0000"), 400, ["actor", "unknown actor"]),
        (lambda d: d.update(actor=[1]), 400, ["actor", "expected an actor id"]),
        (lambda d: d.update(format="other"), 400, ["sketchpose-pose"]),
        (lambda d: d.update(joints=[]), 400, ["joints"]),
    ],
)
def test_bad_exports_are_a_4xx_naming_the_field(
    client: TestClient, posed_demo: dict, edit, status, words
) -> None:
    doc = copy.deepcopy(posed_demo)
    edit(doc)
    _error(
        client.post("/api/export?format=bvh", content=json.dumps(doc), headers=_JSON_HEADERS), status, *words
    )


_JSON_HEADERS = {"content-type": "application/json"}


def test_export_format_body_and_content_type_are_checked(client: TestClient, posed_demo: dict) -> None:
    _error(
        client.post("/api/export?format=fbx", json=posed_demo), 400, "format", "fbx", "'bvh', 'glb', 'json'"
    )
    _error(client.post("/api/export?format=blv", json=posed_demo), 400, "format", "did you mean 'bvh'?")
    _error(client.post("/api/export", content=b"{", headers=_JSON_HEADERS), 400, "not JSON")
    _error(
        client.post("/api/export", content=json.dumps(posed_demo), headers={"content-type": "text/plain"}),
        415,
    )


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    path=st.sampled_from(
        ["actor", "version", "joints", "joints.Hips", "joints.Hips.position", "joints.Spine"]
    ),
    value=_JSON,
)
def test_no_export_input_gives_a_500(client: TestClient, posed_demo: dict, path: str, value: Any) -> None:
    r = client.post("/api/export?format=bvh", json=_bad(posed_demo, path, value))
    assert r.status_code in (200, 400), r.text


def test_a_pose_past_the_deadline_is_a_503_and_the_server_goes_on(
    monkeypatch: pytest.MonkeyPatch, request_json: dict
) -> None:
    import time as clock

    original = routes.pose

    def slow(*args: Any, **kwargs: Any) -> Any:
        clock.sleep(0.5)
        return original(*args, **kwargs)

    monkeypatch.setattr(routes, "WORK_DEADLINE_S", 0.1)
    monkeypatch.setattr(routes, "pose", slow)
    client = TestClient(create_app())
    r = client.post("/api/pose", json=request_json)
    assert r.status_code == 503
    error = r.json()["error"]
    assert error["type"] == "TooSlow" and error["field"] == "request" and "\n" not in error["message"]
    monkeypatch.setattr(routes, "pose", original)
    assert client.post("/api/pose", json=request_json).status_code == 200
