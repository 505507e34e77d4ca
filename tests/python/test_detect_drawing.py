"""Marks on drawings (issue 11, part 3): stick figures drawn with known joints, where the
detected marks must land near those joints; the mirrored labelling; bad input; and
``sketchpose eval marks`` on a drawn dataset whose truth is known by construction."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image
from skimage.draw import disk, line

import sketchpose as sp
from sketchpose.detect import NoFigureError
from sketchpose.detect.drawing import MIN_FIGURE_PX

# A stick figure facing us, in pixels of a 400 x 500 picture: its right side on the image's left.
FIGURE = {
    "Neck": (200, 150),
    "Hips": (200, 290),
    "RightArm": (170, 152),
    "LeftArm": (230, 152),
    "RightForeArm": (120, 215),
    "LeftForeArm": (280, 215),
    "RightHand": (80, 280),
    "LeftHand": (320, 280),
    "RightUpLeg": (185, 292),
    "LeftUpLeg": (215, 292),
    "RightLeg": (160, 380),
    "LeftLeg": (240, 380),
    "RightFoot": (140, 470),
    "LeftFoot": (260, 470),
}
HEAD = ((200, 100), 40)
TOLERANCE = 0.2  # of the torso length (Neck to Hips): PCK@0.2's bound


def stick_figure(joints: dict[str, tuple[int, int]], size=(400, 500), stroke=3, arms_up=False) -> np.ndarray:
    """A grey-paper picture of dark strokes: a head circle, a spine, and each limb as two
    lines through its middle joint, from the spine's top (arms) or bottom (legs)."""
    w, h = size
    img = np.full((h, w, 3), (205, 200, 190), np.uint8)

    def stroke_line(a, b):
        for dx in range(-stroke // 2, stroke // 2 + 1):
            for dy in range(-stroke // 2, stroke // 2 + 1):
                rr, cc = line(a[1] + dy, a[0] + dx, b[1] + dy, b[0] + dx)
                ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
                img[rr[ok], cc[ok]] = (40, 40, 45)

    (cx, cy), r = HEAD
    rr, cc = disk((cy, cx), r + stroke / 2, shape=(h, w))
    img[rr, cc] = (40, 40, 45)
    rr, cc = disk((cy, cx), r - stroke / 2, shape=(h, w))
    img[rr, cc] = (205, 200, 190)  # a drawn circle, not a filled disc
    stroke_line((cx, cy + r), joints["Neck"])
    stroke_line(joints["Neck"], joints["Hips"])
    for side in ("Right", "Left"):
        stroke_line(joints["Neck"], joints[side + "Arm"])
        stroke_line(joints[side + "Arm"], joints[side + "ForeArm"])
        stroke_line(joints[side + "ForeArm"], joints[side + "Hand"])
        stroke_line(joints["Hips"], joints[side + "UpLeg"])
        stroke_line(joints[side + "UpLeg"], joints[side + "Leg"])
        stroke_line(joints[side + "Leg"], joints[side + "Foot"])
    return img


def points(marks) -> dict[str, tuple[float, float]]:
    out = {m.joint: m.xy for m in marks.orient}
    for t in marks.targets:
        out[t.joint] = t.xy
        out.update({v.joint: v.xy for v in t.via})
    return out


def torso(joints) -> float:
    return float(np.linalg.norm(np.subtract(joints["Neck"], joints["Hips"])))


def test_the_marks_of_a_stick_figure_fall_on_its_joints():
    marks = sp.detect(stick_figure(FIGURE), kind="drawing")
    found = points(marks)
    assert set(found) == set(FIGURE)
    for joint, truth in FIGURE.items():
        error = np.linalg.norm(np.subtract(found[joint], truth)) / torso(FIGURE)
        assert error <= TOLERANCE, f"{joint}: {error:.2f} of the torso from {truth}, at {found[joint]}"
    assert all(0 < c <= 1 for c in marks.confidences().values())


def test_ends_are_where_the_strokes_end():
    """Hands and feet are the strokes' ends: much tighter than the joints placed by rule."""
    found = points(sp.detect(stick_figure(FIGURE), kind="drawing"))
    for joint in ("RightHand", "LeftHand", "RightFoot", "LeftFoot"):
        assert np.linalg.norm(np.subtract(found[joint], FIGURE[joint])) <= 6, joint


def test_a_bent_limb_puts_its_elbow_at_the_bend():
    bent = dict(FIGURE, RightForeArm=(100, 160), RightHand=(120, 70))  # the right forearm raised
    found = points(sp.detect(stick_figure(bent), kind="drawing"))
    assert np.linalg.norm(np.subtract(found["RightForeArm"], bent["RightForeArm"])) <= 8
    assert np.linalg.norm(np.subtract(found["RightHand"], bent["RightHand"])) <= 6


def test_the_figure_is_found_anywhere_and_at_any_scale():
    small = {k: (x // 2 + 300, y // 2 + 150) for k, (x, y) in FIGURE.items()}
    global HEAD
    saved = HEAD
    HEAD = ((400, 200), 20)
    try:
        img = stick_figure(small, size=(800, 600), stroke=2)
    finally:
        HEAD = saved
    found = points(sp.detect(img, kind="drawing"))
    for joint, truth in small.items():
        assert np.linalg.norm(np.subtract(found[joint], truth)) / torso(small) <= TOLERANCE, joint


def test_left_and_right_follow_the_front_view_rule_and_the_mirror_swaps_them():
    marks = sp.detect(stick_figure(FIGURE), kind="drawing")
    found, mirrored = points(marks), points(marks.mirrored())
    assert found["RightHand"][0] < found["LeftHand"][0]  # the character's right on the image's left
    for joint, xy in found.items():
        other = joint.replace("Left", "@").replace("Right", "Left").replace("@", "Right")
        assert mirrored[other] == xy
    assert any("front view" in n for n in marks.notes)


def test_the_marks_make_a_request_that_poses():
    marks = sp.detect(stick_figure(FIGURE), kind="drawing")
    result = sp.pose(sp.Actor.default(), sp.parse_request(marks.request()))
    assert result.solutions


def tiny_figure() -> np.ndarray:
    """A stick figure (a head, two arms, two legs) under ``MIN_FIGURE_PX`` across."""
    img = np.full((300, 300, 3), 200, np.uint8)
    n = MIN_FIGURE_PX // 2
    for (r0, c0), (r1, c1) in (
        ((100, 100), (100 + n, 100)),
        ((105, 92), (105, 108)),
        ((100 + n, 100), (110 + n, 92)),
    ):
        rr, cc = line(r0, c0, r1, c1)
        img[rr, cc] = 0
    rr, cc = line(100 + n, 100, 110 + n, 108)
    img[rr, cc] = 0
    return img


@pytest.mark.parametrize(
    ("image", "says"),
    [(np.full((300, 300, 3), 200, np.uint8), "no figure found"), (tiny_figure(), "px across")],
)
def test_no_figure_or_a_tiny_one_is_an_input_error(image, says):
    with pytest.raises(NoFigureError, match=says) as e:
        sp.detect(image, kind="drawing")
    assert e.value.field == "image"


def test_a_line_is_not_a_figure():
    img = np.full((300, 300, 3), 200, np.uint8)
    rr, cc = line(20, 20, 280, 250)
    img[rr, cc] = 0
    with pytest.raises(NoFigureError, match="five"):
        sp.detect(img, kind="drawing")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True)


def test_cli_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path):
    text = tmp_path / "not-an-image.png"
    text.write_text("hello")
    blank = tmp_path / "blank.png"
    Image.fromarray(np.full((200, 200, 3), 230, np.uint8)).save(blank)
    out = tmp_path / "marks.json"
    for image, says in ((text, "not an image"), (blank, "no figure found")):
        r = run("detect", str(image), "--kind", "drawing", "-o", str(out))
        assert r.returncode == 2, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and says in r.stderr
        assert not out.exists()


def test_an_image_over_the_pixel_bound_is_refused(monkeypatch):
    from sketchpose.detect import image as image_module

    monkeypatch.setattr(image_module, "MAX_PIXELS", 1000)
    with pytest.raises(sp.InputError, match="over the bound"):
        sp.detect(stick_figure(FIGURE), kind="drawing")


def test_cli_detect_drawing_writes_marks_and_their_mirror(tmp_path):
    image = tmp_path / "figure.png"
    Image.fromarray(stick_figure(FIGURE)).save(image)
    out = tmp_path / "marks.json"
    r = run("detect", str(image), "--kind", "drawing", "-o", str(out))
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert {t["joint"] for t in doc["request"]["targets"]} == {
        "RightHand",
        "LeftHand",
        "RightFoot",
        "LeftFoot",
    }
    right = next(t for t in doc["request"]["targets"] if t["joint"] == "RightHand")
    mirrored = next(t for t in doc["mirrored"]["targets"] if t["joint"] == "LeftHand")
    assert right["xy"] == mirrored["xy"]
    assert sp.parse_request(doc["request"])


def test_eval_marks_scores_a_drawn_dataset_against_its_truth(tmp_path):
    """Two characters written in the AnimatedDrawings layout: the figure as drawn (every
    joint found: PCK@0.2 of 100 %) and the same picture annotated mirrored (every
    left/right pair swapped)."""
    from sketchpose.evaluate.drawings import JOINTS

    img = stick_figure(FIGURE)
    for name, mirror in (("straight", False), ("swapped", True)):
        folder = tmp_path / "data" / name
        folder.mkdir(parents=True)
        Image.fromarray(img).save(folder / "texture.png")
        lines = ["width: 400", "height: 500", "skeleton:"]
        for ours, theirs in JOINTS.items():
            joint = (
                ours.replace("Left", "@").replace("Right", "Left").replace("@", "Right") if mirror else ours
            )
            x, y = FIGURE[joint]
            lines += [f"- loc:\n  - {x}\n  - {y}\n  name: {theirs}\n  parent: null"]
        (folder / "char_cfg.yaml").write_text("\n".join(lines) + "\n")
    r = run("eval", "marks", str(tmp_path / "data"), "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    results = {c["name"]: c for c in json.loads((tmp_path / "out/results.json").read_text())["characters"]}
    assert results["straight"]["pck_20"] == 1.0 and results["straight"]["swaps"] == 0
    assert results["swapped"]["swaps"] == results["swapped"]["pairs"] == 6
    assert (tmp_path / "out/overlays/straight.png").is_file()
    assert "| straight | drawing |" in (tmp_path / "out/report.md").read_text()
