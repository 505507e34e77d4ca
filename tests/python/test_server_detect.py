"""``POST /api/detect``: the marks of an uploaded picture, as ``sketchpose detect`` finds
them, and its errors in the server's one shape."""

from __future__ import annotations

from pathlib import Path

import pytest

import sketchpose as sp
from sketchpose.detect import MissingExtraError
from sketchpose.server import create_app
from sketchpose.server import detect as server_detect

pytest.importorskip("httpx")
from fastapi.testclient import TestClient

SKIER = Path(__file__).resolve().parents[3] / "shared" / "data" / "photos" / "coco_000000000785_skier.jpg"


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


def test_a_drawing_gives_the_marks_that_detect_finds(client: TestClient) -> None:
    drawing = Path(sp.demo.demo_image())
    r = client.post("/api/detect?kind=drawing", files={"file": ("kid.png", drawing.read_bytes())})
    assert r.status_code == 200, r.text
    assert r.json() == sp.detect(drawing, kind="drawing").document()
    assert len(r.json()["request"]["orient"]) >= 5


@pytest.mark.skipif(not SKIER.is_file(), reason="needs ../shared/data/photos (the COCO skier)")
def test_a_photo_gives_the_marks_that_detect_finds(client: TestClient) -> None:
    pytest.importorskip("mediapipe")
    r = client.post("/api/detect", files={"file": ("skier.jpg", SKIER.read_bytes())})
    assert r.status_code == 200, r.text
    assert r.json() == sp.detect(SKIER).document()


def test_what_is_not_a_picture_is_a_400_naming_the_upload_not_the_server_file(client: TestClient) -> None:
    r = client.post("/api/detect?kind=drawing", files={"file": ("notes.png", b"not a picture at all")})
    assert r.status_code == 400
    error = r.json()["error"]
    assert error["field"] == "image" and "notes.png" in error["message"]
    assert "sketchpose-detect-" not in error["message"] and "\n" not in error["message"]


def test_an_unknown_kind_is_a_400_naming_it(client: TestClient) -> None:
    r = client.post("/api/detect?kind=sketch", files={"file": ("a.png", b"x")})
    assert r.status_code == 400 and r.json()["error"]["field"] == "kind"


def test_without_the_photo_extra_the_answer_says_what_to_install(client: TestClient, monkeypatch) -> None:
    def missing(*args, **kwargs):
        raise MissingExtraError()

    monkeypatch.setattr(server_detect, "detect", missing)
    r = client.post("/api/detect", files={"file": ("a.jpg", b"x")})
    assert r.status_code == 501
    error = r.json()["error"]
    assert error["type"] == "MissingExtra" and "pip install 'sketchpose[photo]'" in error["message"]
