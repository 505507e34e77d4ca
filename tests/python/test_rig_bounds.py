"""The bounds on a rig file (size, joints, depth, name length, glTF nodes) and on the
server's store of uploads: each refused with one line that names the file and the bound,
before the work it bounds."""

from __future__ import annotations

import io
import os
import threading
import warnings
from pathlib import Path

import httpx
import pytest
from support.glb import write_glb
from support.humanoid import humanoid_bvh
from support.servers import serve_in_process

import sketchpose as sp
from sketchpose.errors import RigError
from sketchpose.rigs import read_rig
from sketchpose.rigs.bvh import parse_bvh
from sketchpose.rigs.rig import MAX_DEPTH, MAX_GLTF_NODES, MAX_JOINTS, MAX_NAME_CHARS, MAX_RIG_FILE_BYTES
from sketchpose.server import actors, create_app

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # starlette's note about httpx versions
    from fastapi.testclient import TestClient

ROOT_CHANNELS = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"


def bvh(chain: int, siblings: int = 0, name: str = "j", frames: int = 1) -> str:
    """A root with a chain of ``chain`` joints below it (``chain + 1`` deep) and
    ``siblings`` more joints beside the chain's first; ``name`` prefixes the names."""
    lines = ["HIERARCHY", f"ROOT {name}0", "{", "OFFSET 0 0 0", ROOT_CHANNELS]
    for i in range(siblings):
        lines += [f"JOINT {name}s{i}", "{", "OFFSET 1 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation", "}"]
    for i in range(1, chain + 1):
        lines += [f"JOINT {name}{i}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["}"] * (chain + 1)
    row = " ".join(["0.5"] * (6 + 3 * (chain + siblings)))
    lines += ["MOTION", f"Frames: {frames}", "Frame Time: 0.033", *([row] * frames)]
    return "\n".join(lines) + "\n"


def glb(nodes: list[dict], joints: list[int]) -> bytes:
    doc = {"asset": {"version": "2.0"}, "nodes": nodes, "skins": [{"joints": joints}], "scene": 0}
    doc["scenes"] = [{"nodes": [0]}]
    return write_glb(doc)


def glb_chain(count: int, loose: int = 0, name: str = "j") -> bytes:
    nodes = [{"name": f"{name}{i}", "translation": [0, 0.1, 0], "children": [i + 1]} for i in range(count)]
    del nodes[-1]["children"]
    return glb(nodes + [{} for _ in range(loose)], list(range(count)))


def refusal(path: Path) -> str:
    with pytest.raises(RigError) as info:
        sp.Actor.load(path)
    message = str(info.value)
    assert "\n" not in message and info.value.field == "actor"
    assert message.startswith(f"actor: {path}: "), message
    return message


def test_a_rig_at_every_bound_loads(tmp_path: Path) -> None:
    # 1000 joints, 256 deep, names of 256 characters: the largest rig admitted.
    long = "n" * (MAX_NAME_CHARS - 4)
    path = tmp_path / "largest.bvh"
    # The bounds are the readers'; a chain has no limbs, so it becomes no actor (see
    # test_rigs_roles.py), and is read as a rig only.
    path.write_text(bvh(MAX_DEPTH - 1, MAX_JOINTS - MAX_DEPTH, long))
    rig = read_rig(path)
    assert len(rig) == MAX_JOINTS
    assert max(map(len, rig.names)) == MAX_NAME_CHARS
    path = tmp_path / "largest.glb"
    path.write_bytes(glb_chain(MAX_DEPTH))
    assert len(read_rig(path)) == MAX_DEPTH


def test_a_deep_bvh_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "deep.bvh"
    path.write_text(bvh(MAX_DEPTH))  # one joint deeper than the bound
    message = refusal(path)
    assert f"more than {MAX_DEPTH} joints deep; at most {MAX_DEPTH} are supported" in message


def test_a_bvh_with_too_many_joints_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "wide.bvh"
    path.write_text(bvh(1, siblings=MAX_JOINTS))  # 1002 joints, side by side
    assert f"more than {MAX_JOINTS} joints; at most {MAX_JOINTS} are supported" in refusal(path)


def test_a_long_joint_name_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "long.bvh"
    path.write_text(bvh(2).replace("JOINT j1", "JOINT " + "x" * 100_000))
    message = refusal(path)
    assert f"line 6: a joint name of 100000 characters; at most {MAX_NAME_CHARS}" in message
    assert len(message) < 200  # the name itself is not quoted
    path = tmp_path / "long.glb"
    path.write_bytes(glb_chain(3, name="y" * 1000))
    assert f"a name of 1001 characters; at most {MAX_NAME_CHARS} are supported" in refusal(path)


@pytest.mark.parametrize("suffix", [".bvh", ".glb"])
def test_an_oversized_file_is_refused_before_it_is_read(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"huge{suffix}"
    with path.open("wb") as f:  # sparse: no time or disk spent on the zeros
        f.write(b"HIERARCHY\n" if suffix == ".bvh" else glb_chain(2))
        f.truncate(MAX_RIG_FILE_BYTES + 1)
    assert f"{MAX_RIG_FILE_BYTES + 1} bytes; at most {MAX_RIG_FILE_BYTES} (64 MiB)" in refusal(path)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    path = tmp_path / "pipe.bvh"
    os.mkfifo(path)
    errors: list[str] = []
    reader = threading.Thread(target=lambda: errors.append(refusal(path)), daemon=True)
    reader.start()
    reader.join(30)  # today's reader opened it and waited for a writer for ever
    try:
        assert not reader.is_alive() and errors and "not a regular file" in errors[0]
    finally:
        if reader.is_alive():  # let it go: a writer that closes at once
            os.close(os.open(path, os.O_WRONLY | os.O_NONBLOCK))


def test_a_deep_glb_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "deep.glb"
    path.write_bytes(glb_chain(MAX_DEPTH + 1))
    assert f"more than {MAX_DEPTH} joints deep; at most {MAX_DEPTH} are supported" in refusal(path)


def test_a_glb_with_many_nodes_is_refused_before_it_is_parsed(tmp_path: Path) -> None:
    path = tmp_path / "loose.glb"
    path.write_bytes(glb_chain(2, loose=200_000))  # pygltflib would take minutes over these
    assert f"200002 nodes; at most {MAX_GLTF_NODES} are supported" in refusal(path)


def test_a_glb_with_too_many_joints_is_refused(tmp_path: Path) -> None:
    nodes = [{"name": "root", "children": list(range(1, MAX_JOINTS + 1))}]
    nodes += [{"name": f"j{i}", "translation": [0, 1, 0]} for i in range(MAX_JOINTS)]
    path = tmp_path / "wide.glb"
    path.write_bytes(glb(nodes, list(range(MAX_JOINTS + 1))))
    assert f"{MAX_JOINTS + 1} joints; at most {MAX_JOINTS} are supported" in refusal(path)


def test_a_cycle_below_a_tree_is_found(tmp_path: Path) -> None:
    # Nodes 2 -> 3 -> 2 form a cycle that no root reaches; node 4 hangs below it.
    nodes = [{"name": "a", "children": [1]}, {"name": "b"}, {"children": [3]}, {"children": [2, 4]}, {}]
    path = tmp_path / "cycle.glb"
    path.write_bytes(glb(nodes, [0, 1]))
    message = refusal(path)
    assert "the node graph has a cycle through node" in message and message[-1] in "23"


def test_a_bvh_clip_keeps_its_values_exactly(tmp_path: Path) -> None:
    # The motion is read a line at a time; the values and their layout are the file's.
    text = bvh(2, frames=3).replace("0.5 0.5 0.5\n", "0.5 0.5 -1e-3\n", 1)
    clip = parse_bvh(text)
    assert clip.motion.shape == (3, 12)
    assert clip.motion[0, -1] == -1e-3 and (clip.motion[1:] == 0.5).all()
    split = text.replace("Frame Time: 0.033\n", "Frame Time: 0.033\n0.5\n\n").replace("\n0.5 ", "\n", 1)
    assert (parse_bvh(split).motion == clip.motion).all()  # a frame over two lines


def _upload(client: TestClient, text: str) -> str:
    response = client.post("/api/actors", files={"file": ("clip.bvh", io.BytesIO(text.encode()))})
    assert response.status_code == 201, response.text
    return response.json()["id"]


def _gone(client: TestClient, demo_json: dict, key: str) -> bool:
    """Whether the server no longer knows the actor ``key``: a pose for it is refused as
    an unknown ``actor`` (a known one fails later, on the demo's joint names)."""
    request = {**demo_json, "actor": key, "image": {**demo_json["image"], "path": None}}
    del request["image"]["path"]
    response = client.post("/api/pose", json=request)
    error = response.json().get("error", {})
    return response.status_code == 400 and error.get("field") == "actor" and key in error["message"]


def test_the_upload_store_keeps_the_newest_by_count(demo_json: dict) -> None:
    client = TestClient(create_app())
    keys = [_upload(client, humanoid_bvh()) for _ in range(actors.MAX_UPLOADED_ACTORS + 3)]
    assert [_gone(client, demo_json, k) for k in keys] == [True] * 3 + [False] * actors.MAX_UPLOADED_ACTORS


def test_the_upload_store_keeps_the_newest_by_bytes(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, demo_json: dict
) -> None:
    clip = humanoid_bvh(frames=2000)  # 2000 frames x 54 channels: 864 kB of motion
    (tmp_path / "clip.bvh").write_text(clip)
    size = actors.footprint(sp.Actor.load(tmp_path / "clip.bvh"))
    assert size >= 2000 * 12 * 8
    monkeypatch.setattr(actors, "MAX_UPLOADED_BYTES", 3 * size)  # room for three
    client = TestClient(create_app())
    keys = [_upload(client, clip) for _ in range(6)]
    assert [_gone(client, demo_json, k) for k in keys] == [True] * 3 + [False] * 3


def test_the_server_answers_health_while_an_upload_is_parsed() -> None:
    # About 5 MB of clip: parsed in the thread pool for a second or more, while the
    # event loop answers /api/health. Ordering, not a time limit: health comes back first.
    clip = humanoid_bvh(frames=25_000).encode()
    sent, done = threading.Event(), threading.Event()
    statuses: list[int] = []

    def body() -> object:
        boundary = b"sketchpose-boundary"
        head = b'--%s\r\nContent-Disposition: form-data; name="file"; filename="big.bvh"\r\n\r\n' % boundary
        yield head
        for start in range(0, len(clip), 1 << 20):
            yield clip[start : start + (1 << 20)]
        yield b"\r\n--%s--\r\n" % boundary
        sent.set()

    with serve_in_process() as url:

        def upload() -> None:
            headers = {"Content-Type": "multipart/form-data; boundary=sketchpose-boundary"}
            response = httpx.post(f"{url}api/actors", content=body(), headers=headers, timeout=120)
            statuses.append(response.status_code)
            done.set()

        thread = threading.Thread(target=upload)
        thread.start()
        assert sent.wait(60)
        health = httpx.get(f"{url}api/health", timeout=60)
        answered_first = not done.is_set()
        thread.join(120)
    assert health.status_code == 200 and statuses == [201]
    assert answered_first


def test_uploads_beyond_the_parses_at_once_wait_then_hear_busy(monkeypatch: pytest.MonkeyPatch) -> None:
    from fastapi.testclient import TestClient

    from sketchpose.server import actors, create_app

    turns = threading.BoundedSemaphore(1)
    monkeypatch.setattr(actors, "_parsing", turns)
    monkeypatch.setattr(actors, "PARSE_WAIT_S", 0.2)
    client = TestClient(create_app())
    clip = humanoid_bvh().encode()
    assert turns.acquire(timeout=1)  # another upload is being read
    try:
        r = client.post("/api/actors", files={"file": ("clip.bvh", clip)})
    finally:
        turns.release()
    assert r.status_code == 503
    error = r.json()["error"]
    assert error["type"] == "Busy" and error["field"] == "file" and "try again" in error["message"]
    assert client.post("/api/actors", files={"file": ("clip.bvh", clip)}).status_code == 201
    assert turns.acquire(blocking=False)  # every turn was given back, the refused one's too
    turns.release()
