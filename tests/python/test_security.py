"""No file is read that was not asked for: a rig's external references (uploads never,
the CLI only beside the rig) and a request's ``image.path`` (inside the request's folder,
regular, bounded). Each case once read the file, blocked or ran out of memory."""

from __future__ import annotations

import base64
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import pygltflib
import pytest
from support.glb import read_glb, write_glb

import sketchpose as sp
from sketchpose.server import create_app

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # starlette's note about httpx versions
    from fastapi.testclient import TestClient

ROBOT = Path(__file__).resolve().parents[2] / "testdata" / "rigs" / "RobotExpressive.glb"
SECRET = b"SKETCHPOSE-SECRET-7f3a9c"


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    # A timeout: a FIFO once blocked the CLI forever.
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True, cwd=cwd, timeout=90
    )


def _refused(r: subprocess.CompletedProcess[str], *words: str) -> str:
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sketchpose: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.fixture
def secret(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A file the user never asked sketchpose to read, in a folder of its own."""
    path = tmp_path_factory.mktemp("private") / "secret.bin"
    path.write_bytes(SECRET * 20_000)  # longer than the robot's buffer: every view reads it
    return path


def _robot_glb(buffer_uri: str | None = None, image_uri: str | None = None) -> bytes:
    """The robot GLB, its BIN chunk kept, with ``buffers[0].uri`` / an image's uri set.
    Built by editing the JSON chunk: pygltflib's ``save_to_bytes`` would follow the uri."""
    doc, rest = read_glb(ROBOT.read_bytes())
    if buffer_uri is not None:
        doc["buffers"][0]["uri"] = buffer_uri
    if image_uri is not None:
        doc["images"] = [{"uri": image_uri}]
    return write_glb(doc, rest)


def _robot_gltf(folder: Path, uri: str) -> Path:
    """The robot as a ``.gltf`` in ``folder`` whose buffer is ``uri`` (its data is not written)."""
    gltf = pygltflib.GLTF2().load(str(ROBOT))
    gltf.buffers[0].uri = uri
    gltf.set_binary_blob(None)
    path = folder / "robot.gltf"
    path.write_text(gltf.gltf_to_json())
    return path


def _robot_bin() -> bytes:
    return pygltflib.GLTF2().load(str(ROBOT)).binary_blob()


# ------------------------------------------------------------------ server uploads


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


def _rest_pose(actor_json: dict[str, Any], actor_id: str) -> dict[str, Any]:
    joints = {
        j["name"]: {
            "local_rotation": j["rest_rotation"],
            "world_rotation": j["rest_rotation"],  # the root's world rotation is its local one
            "position": j["rest_position"],
        }
        for j in actor_json["joints"]
    }
    return {"format": "sketchpose-pose", "version": 1, "actor": actor_id, "joints": joints}


def _upload_then_export(client: TestClient, name: str, data: bytes) -> list[Any]:
    """Uploads ``data`` and, if the upload is accepted, exports its rest pose in every format."""
    upload = client.post("/api/actors", files={"file": (name, data)})
    responses = [upload]
    if upload.status_code == 201:
        doc = _rest_pose(upload.json()["actor"], upload.json()["id"])
        responses += [client.post(f"/api/export?format={fmt}", json=doc) for fmt in ("glb", "bvh", "json")]
    return responses


@pytest.mark.parametrize("target", ["secret", "/etc/passwd", "/proc/self/environ", "../../secret"])
def test_an_uploaded_glb_never_reads_the_file_its_buffer_names(
    client: TestClient, secret: Path, target: str
) -> None:
    uris = {"secret": str(secret), "../../secret": f"../../{secret.parent.name}/secret.bin"}
    uri = uris.get(target, target)
    responses = _upload_then_export(client, "robot.glb", _robot_glb(buffer_uri=uri))
    markers = [SECRET]
    if target == "/etc/passwd":
        markers.append(Path("/etc/passwd").read_bytes()[:24])
    for r in responses:
        for m in markers:
            assert m not in r.content, (r.request.url, r.status_code)
    error = responses[0].json().get("error", {})
    assert responses[0].status_code == 400, responses[0].text
    assert "buffers[0].uri" in error["message"] and "not allowed in an upload" in error["message"]
    assert error.get("field") in (None, "file")


def test_an_uploaded_gltf_with_an_external_buffer_or_image_is_refused(
    client: TestClient, secret: Path
) -> None:
    gltf = pygltflib.GLTF2().load(str(ROBOT))
    gltf.buffers[0].uri = str(secret)
    gltf.set_binary_blob(None)
    for name, data, field in [
        ("robot.gltf", gltf.gltf_to_json().encode(), "buffers[0].uri"),
        ("robot.glb", _robot_glb(image_uri=str(secret)), "images[0].uri"),
    ]:
        responses = _upload_then_export(client, name, data)
        assert all(SECRET not in r.content for r in responses)
        assert responses[0].status_code == 400, (name, responses[0].text)
        assert field in responses[0].json()["error"]["message"]


def test_an_uploaded_glb_with_embedded_data_still_exports(client: TestClient) -> None:
    responses = _upload_then_export(client, "robot.glb", ROBOT.read_bytes())
    assert [r.status_code for r in responses] == [201, 200, 200, 200]
    assert responses[1].content[:4] == b"glTF"


# ------------------------------------------------------------------ CLI rigs


@pytest.mark.parametrize("how", ["absolute", "dotdot", "symlink"])
def test_the_cli_never_follows_a_buffer_out_of_the_rig_folder(tmp_path: Path, secret: Path, how: str) -> None:
    folder = tmp_path / "rig"
    folder.mkdir()
    uris = {"absolute": str(secret), "dotdot": f"../../{secret.parent.name}/secret.bin"}
    uri = uris.get(how, "link.bin")
    if how == "dotdot":  # the same file, reached from the rig's folder by ..
        assert (folder / uri).resolve() == secret.resolve()
    (folder / "link.bin").symlink_to(secret)
    out = tmp_path / "posed.glb"
    r = run("convert", str(_robot_gltf(folder, uri)), str(out))
    _refused(r, "buffers[0].uri", "outside the folder")
    assert not out.exists()


def test_the_cli_refuses_a_buffer_that_is_a_fifo_without_waiting(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "robot.bin")
    r = run("convert", str(_robot_gltf(tmp_path, "robot.bin")), str(tmp_path / "posed.glb"))
    _refused(r, "buffers[0].uri", "FIFO")


@pytest.mark.parametrize(
    ("uri", "file"),
    [
        ("robot.bin", "robot.bin"),
        ("robot%20data.bin", "robot data.bin"),  # a URI's path is percent-encoded
        ("sub/../robot.bin", "robot.bin"),
        ("data:application/gltf-buffer;base64,", None),  # glTF's own data URI type
    ],
)
def test_the_cli_reads_a_buffer_beside_the_rig(tmp_path: Path, uri: str, file: str | None) -> None:
    data = _robot_bin()
    (tmp_path / "sub").mkdir()
    if file is None:
        uri += base64.b64encode(data).decode()
    else:
        (tmp_path / file).write_bytes(data)
    out = tmp_path / "posed.glb"
    r = run("convert", str(_robot_gltf(tmp_path, uri)), str(out))
    assert r.returncode == 0, r.stderr
    posed = pygltflib.GLTF2().load(str(out))
    assert posed.buffers[0].uri is None
    assert posed.binary_blob()[: len(data)] == data  # the rig's buffer, then the clip's values
    assert sp.Actor.load(out).names == sp.Actor.load(ROBOT).names


# ------------------------------------------------------------------ CLI image.path


def _request(folder: Path, demo_json: dict, path: str) -> Path:
    req = dict(demo_json, image={"width": 216, "height": 475, "path": path})
    (folder / "req.json").write_text(json.dumps(req))
    return folder / "req.json"


@pytest.fixture
def drawing() -> bytes:
    return Path(sp.demo.demo_image()).read_bytes()


@pytest.mark.parametrize(
    ("path", "words"),
    [
        ("/etc/shadow", ["outside the folder", "--allow-image-outside"]),
        ("/etc/passwd", ["outside the folder"]),
        ("/proc/self/environ", ["outside the folder"]),
        ("../../../../etc/passwd", ["outside the folder"]),
        ("../drawing.png", ["outside the folder"]),  # a real picture, one folder up
        ("link.png", ["outside the folder"]),  # a link inside to the same picture
        ("nowhere.png", ["does not exist"]),
        ("sub", ["a directory"]),
        ("fifo.png", ["a FIFO"]),
        ("big.png", ["MB", "100 MB allowed"]),
    ],
)
def test_image_path_stays_inside_the_request_folder(
    tmp_path: Path, demo_json: dict, drawing: bytes, path: str, words: list[str]
) -> None:
    (tmp_path / "drawing.png").write_bytes(drawing)
    folder = tmp_path / "request"
    (folder / "sub").mkdir(parents=True)
    (folder / "link.png").symlink_to(tmp_path / "drawing.png")
    os.mkfifo(folder / "fifo.png")
    with (folder / "big.png").open("wb") as f:
        f.truncate(100 * 10**6 + 1)  # sparse: no disk used
    out = tmp_path / "out"
    line = _refused(run("pose", str(_request(folder, demo_json, path)), "-o", str(out)), *words)
    assert line.startswith("sketchpose: error: image.path: ")
    assert not out.exists() or not any(out.iterdir())


def test_allow_image_outside_reads_a_picture_elsewhere_but_never_a_device(
    tmp_path: Path, demo_json: dict, drawing: bytes
) -> None:
    (tmp_path / "drawing.png").write_bytes(drawing)
    folder = tmp_path / "request"
    folder.mkdir()
    req = _request(folder, demo_json, "../drawing.png")
    r = run("pose", str(req), "-o", str(tmp_path / "out"), "--allow-image-outside")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "overlay.png").is_file()
    req = _request(folder, demo_json, "/dev/zero")  # once a MemoryError
    _refused(run("pose", str(req), "-o", str(tmp_path / "out2"), "--allow-image-outside"), "a device")


def test_allow_image_outside_is_documented() -> None:
    r = run("pose", "--help")
    assert "--allow-image-outside" in r.stdout
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "--allow-image-outside" in readme
