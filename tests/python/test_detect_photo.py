"""Detection on real photos, through MediaPipe: run where the optional photo extra is
installed (`pip install 'sketchpose[photo]'`, as CI does), skipped with that reason
otherwise."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "mediapipe.tasks.python.vision",
    reason="the optional photo extra is not installed: pip install 'sketchpose[photo]'",
)

import sketchpose as sp
from sketchpose.detect.landmarker import LANDMARKS, detect_people

PHOTOS = Path(__file__).resolve().parents[3] / "shared" / "data" / "photos"
SKIER = PHOTOS / "coco_000000000785_skier.jpg"
ASTRONAUT = PHOTOS / "astronaut_eileen_collins.png"
needs_photos = pytest.mark.skipif(
    not SKIER.is_file(), reason=f"{PHOTOS} is absent (the shared photos are not on this machine)"
)


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True, timeout=300
    )


def test_an_empty_picture_has_no_person():
    with pytest.raises(sp.InputError, match="image: no person found"):
        sp.detect(np.full((240, 320, 3), 200, np.uint8))


@needs_photos
def test_the_skier_is_found_within_a_fifth_of_the_torso_at_90_percent_of_the_annotated_joints():
    truth = json.loads(SKIER.with_name(SKIER.stem + ".keypoints.json").read_text())["people"][0]["keypoints"]
    people = detect_people(np.asarray(__import__("PIL.Image").Image.open(SKIER).convert("RGB")))
    assert len(people) == 1
    mid = lambda a, b: (np.array(truth[a][:2]) + truth[b][:2]) / 2  # noqa: E731
    torso = np.linalg.norm(mid("left_shoulder", "right_shoulder") - mid("left_hip", "right_hip"))
    visible = [n for n, (_, _, v) in truth.items() if v > 0]
    errors = [np.linalg.norm(people.xy[0][LANDMARKS.index(n)] - truth[n][:2]) for n in visible]
    assert len(visible) == 17
    assert np.mean(np.array(errors) <= 0.2 * torso) >= 0.9


@needs_photos
def test_detect_writes_a_request_that_pose_runs(tmp_path):
    marks = tmp_path / "marks.json"
    r = run("detect", str(SKIER), "-o", str(marks))
    assert r.returncode == 0, r.stderr
    doc = json.loads(marks.read_text())
    req = sp.parse_request(doc["request"])
    assert len(req.orient) >= 5 and len(req.targets) == 4
    assert set(doc["confidence"]) == {m.joint for m in req.orient} | {t.joint for t in req.targets} | {
        v.joint for t in req.targets for v in t.via
    } | {m.joint for m in req.face}
    assert {m.joint for m in req.face} <= {"Nose", "LeftEye", "RightEye", "LeftEar", "RightEar"}
    assert all(0.5 <= c <= 1 for c in doc["confidence"].values())
    assert (marks.parent / req.image.path).resolve() == SKIER.resolve()
    out = tmp_path / "posed"
    (tmp_path / "req.json").write_text(json.dumps(doc["request"]))
    r = run("pose", str(tmp_path / "req.json"), "-o", str(out), "--allow-image-outside")
    assert r.returncode == 0, r.stderr


@needs_photos
@pytest.mark.parametrize("photo", [SKIER, ASTRONAUT], ids=["skier", "astronaut"])
def test_photo_poses_the_actor_and_draws_the_marks(tmp_path, photo):
    out = tmp_path / "out"
    r = run("photo", str(photo), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["overlay.png", "result.json", "views.png"]
    result = json.loads((out / "result.json").read_text())
    # The marks are posed: the torso's residual is a few pixels of a torso of hundreds.
    assert result["orientation"]["residual_px"] < 15


@needs_photos
def test_the_astronaut_is_oriented_by_her_shoulders_and_face():
    marks = sp.detect(ASTRONAUT)
    assert marks.face_sites
    assert {m.joint for m in marks.orient} >= {"Neck", "LeftArm", "RightArm", "Nose"}
    assert not {"Hips", "LeftUpLeg", "RightUpLeg"} & {m.joint for m in marks.orient}  # out of the picture


def test_asking_for_a_person_who_is_not_there_names_how_many_were_found(tmp_path):
    from PIL import Image

    Image.new("RGB", (320, 240), (200, 200, 200)).save(tmp_path / "empty.png")
    r = run("photo", str(tmp_path / "empty.png"), "-o", str(tmp_path / "out"))
    assert r.returncode == 2 and r.stderr.strip() == "sketchpose: error: image: no person found in the photo"
    assert not (tmp_path / "out").exists()


@needs_photos
@pytest.mark.skipif(shutil.which("strace") is None, reason="strace is not installed (CI installs it)")
def test_nothing_the_detector_does_leaves_the_machine(tmp_path: Path) -> None:
    """MediaPipe's Tasks library posts usage metrics to Google (its NOTICE). Watched at
    the system calls, a detection connects to no address off this machine and looks up no
    name: its uploader is sent to a closed local port."""
    calls = tmp_path / "calls.txt"
    env = {
        k: v for k, v in os.environ.items() if "proxy" not in k.lower()
    }  # the user's own proxy, if any, is replaced
    r = subprocess.run(
        ["strace", "-f", "-qq", "-e", "trace=connect,sendto,sendmsg,sendmmsg", "-o", str(calls),
         sys.executable, "-m", "sketchpose", "detect", str(SKIER), "-o", str(tmp_path / "marks.json")],
        capture_output=True, text=True, timeout=300, env=env,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    inet = [line for line in calls.read_text().splitlines() if "AF_INET" in line]
    assert inet, "the detector made no connection at all: is the uploader still there to be blocked?"
    for line in inet:
        assert 'inet_addr("127.0.0.1")' in line or "::1" in line, line
        assert "htons(53)" not in line, line  # no name looked up
