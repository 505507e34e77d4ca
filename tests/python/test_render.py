"""Overlay and three-view PNGs, and the atomic writes under them."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sketchpose.atomic import atomic_path, write_atomic, write_json_atomic
from sketchpose.render import (
    BODY_ALPHA,
    BODY_COLOR,
    LEFT_COLOR,
    MARK_STYLES,
    overlay_layout,
    overlay_png,
    views_png,
)

CHAR4 = Path(__file__).resolve().parents[3] / "shared/data/drawings_2d_keypoints/char4/texture.png"
needs_char4 = pytest.mark.skipif(not CHAR4.exists(), reason="shared/ drawings not present")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

MARKS = [
    {"joint": "Hips", "xy": (92, 326), "kind": "orient"},
    {"joint": "Spine1", "xy": (113, 193), "kind": "orient"},
    {"joint": "Neck", "xy": (124, 68), "kind": "orient"},
    {"joint": "RightArm", "xy": (87, 198), "kind": "orient"},
    {"joint": "LeftArm", "xy": (138, 189), "kind": "orient"},
    {"joint": "RightUpLeg", "xy": (64, 328), "kind": "orient"},
    {"joint": "LeftUpLeg", "xy": (120, 323), "kind": "orient"},
    {"joint": "RightHand", "xy": (22, 64), "kind": "target"},
    {"joint": "RightForeArm", "xy": (36, 152), "kind": "via"},
    {"joint": "LeftHand", "xy": (198, 54), "kind": "target"},
    {"joint": "LeftForeArm", "xy": (185, 147), "kind": "via"},
    {"joint": "RightFoot", "xy": (31, 467), "kind": "target"},
    {"joint": "RightLeg", "xy": (45, 393), "kind": "via"},
    {"joint": "LeftFoot", "xy": (124, 458), "kind": "target"},
    {"joint": "LeftLeg", "xy": (124, 388), "kind": "via"},
]
BONES = [
    ("Hips", "Spine1"), ("Spine1", "Neck"),
    ("Spine1", "RightArm"), ("RightArm", "RightForeArm"), ("RightForeArm", "RightHand"),
    ("Spine1", "LeftArm"), ("LeftArm", "LeftForeArm"), ("LeftForeArm", "LeftHand"),
    ("Hips", "RightUpLeg"), ("RightUpLeg", "RightLeg"), ("RightLeg", "RightFoot"),
    ("Hips", "LeftUpLeg"), ("LeftUpLeg", "LeftLeg"), ("LeftLeg", "LeftFoot"),
]  # fmt: skip
XY = {m["joint"]: m["xy"] for m in MARKS}


def skeleton_3d() -> tuple[np.ndarray, list[int | None], list[str]]:
    names = [m["joint"] for m in MARKS]
    index = {n: i for i, n in enumerate(names)}
    positions = np.array(
        [[(x - 92) / 250, (475 - y) / 250, 0.05 * np.sin(i)] for i, (x, y) in enumerate(XY.values())]
    )
    parents: list[int | None] = [None] * len(names)
    for a, b in BONES:
        parents[index[b]] = index[a]
    return positions, parents, names


def read_png(path: Path) -> np.ndarray:
    assert path.read_bytes()[:8] == PNG_MAGIC
    with Image.open(path) as im:
        assert im.format == "PNG"
        im.verify()
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def no_temp_files(directory: Path) -> bool:
    return not [p for p in directory.iterdir() if p.name.endswith(".tmp")]


# --------------------------------------------------------------------------- overlay


@needs_char4
def test_overlay_of_char4(tmp_path: Path) -> None:
    out = tmp_path / "overlay.png"
    segments = [(XY[a], XY[b]) for a, b in BONES]
    overlay_png(
        out,
        width=216,
        height=475,
        image_path=CHAR4,
        marks=MARKS,
        bones_px=segments,
        title="char4",
    )
    pixels = read_png(out)
    layout = overlay_layout(216, 475, title="char4")
    assert pixels.shape[:2] == (layout.height_px, layout.width_px)
    # 2-3x magnification for a small drawing
    assert 2.0 <= layout.scale_x <= 3.0 and 2.0 <= layout.scale_y <= 3.0
    assert 400 <= pixels.shape[1] <= 700 and 900 <= pixels.shape[0] <= 1500
    assert no_temp_files(tmp_path)


def test_overlay_on_a_white_canvas_draws_the_bone(tmp_path: Path) -> None:
    out = tmp_path / "bone.png"
    a, b = (40.0, 50.0), (160.0, 250.0)
    overlay_png(out, width=200, height=300, marks=[], bones_px=[(a, b)], title=None)
    pixels = read_png(out).astype(int)
    layout = overlay_layout(200, 300)
    assert pixels.shape[:2] == (layout.height_px, layout.width_px)

    def patch(x: float, y: float, r: int = 3) -> np.ndarray:
        u, v = layout.to_output(x, y)
        return pixels[round(v) - r : round(v) + r + 1, round(u) - r : round(u) + r + 1]

    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    assert (patch(*mid) < 200).any(axis=-1).any(), "no ink at the bone's midpoint"
    # far from the bone (and from the header band) the canvas stays white
    assert (patch(170, 60) >= 250).all()
    assert (patch(30, 280) >= 250).all()


def test_overlay_fills_the_body_capsule_see_through(tmp_path: Path) -> None:
    """Within the capsule's radius of its axis (its ends included) the white canvas takes the
    body's colour at its opacity; beyond it, nothing; two overlapping capsules are no darker."""
    out = tmp_path / "body.png"
    a, b, r = (60.0, 60.0), (60.0, 200.0), 20.0
    overlay_png(
        out, width=200, height=300, marks=[], bones_px=[], body_px=[(a, b, r), ((60, 120), (140, 120), r)]
    )
    pixels = read_png(out).astype(int)
    layout = overlay_layout(200, 300)
    tint = [round(255 + (int(BODY_COLOR[k : k + 2], 16) - 255) * BODY_ALPHA) for k in (1, 3, 5)]

    def at(x: float, y: float) -> np.ndarray:
        u, v = layout.to_output(x, y)
        return pixels[round(v), round(u)]

    for inside in [(60 + 0.8 * r, 90), (60, 60 - 0.8 * r), (60, 200 + 0.8 * r), (60, 120), (130, 120)]:
        assert np.abs(at(*inside) - tint).max() <= 2, inside
    for outside in [(60 + 1.3 * r, 90), (60, 60 - 1.3 * r), (160, 200)]:
        assert (at(*outside) >= 250).all(), outside


def test_the_demos_overlay_shows_the_body_behind_the_skeleton(tmp_path: Path) -> None:
    """The CLI's overlay.png: the body's silhouette covers the posed chest and the forearms'
    middles, wider across the torso than across a forearm, and leaves the corners alone."""
    import sketchpose as sp
    from sketchpose.demo import DEMO_DIR
    from sketchpose.outputs import _body_px

    request = sp.parse_request((DEMO_DIR / "request.json").read_text())
    actor = sp.Actor.default()
    result = sp.pose(actor, request)
    px = result.orientation.project(result.solutions[0].positions)
    index = {n: i for i, n in enumerate(actor.names)}
    body = _body_px(result, actor)

    def radius(a: str, b: str) -> float:
        """The radius of the capsule along the bone from joint a to joint b."""
        return next(r for p, q, r in body if np.allclose(p, px[index[a]]) and np.allclose(q, px[index[b]]))

    s = result.orientation.scale_px_per_m
    assert s is not None
    assert radius("Spine", "Spine1") > 1.5 * radius("LeftForeArm", "LeftHand")
    # A limb's half-width is a share of its bone's length in the picture's scale: 0.035 to 0.065 m.
    assert 0.035 * s - 1e-9 <= radius("LeftForeArm", "LeftHand") <= 0.065 * s + 1e-9
    out = tmp_path / "overlay.png"
    w, h = request.image.width, request.image.height
    overlay_png(out, width=w, height=h, marks=[], bones_px=[], body_px=body)
    pixels = read_png(out).astype(int)
    layout = overlay_layout(w, h)
    for a, b in [("Spine", "Spine1"), ("LeftForeArm", "LeftHand"), ("RightLeg", "RightFoot")]:
        u, v = layout.to_output(*(px[index[a]] + px[index[b]]) / 2)
        assert (pixels[round(v), round(u)] < 250).any(), (a, b)
    for corner in [(2, 2), (w - 2, h / 2)]:
        u, v = layout.to_output(*corner)
        assert (pixels[round(v), round(u)] >= 250).all(), corner


def test_overlay_marks_change_pixels_where_they_are(tmp_path: Path) -> None:
    out = tmp_path / "marks.png"
    marks = [
        {"joint": "Hips", "xy": (50, 50), "kind": "orient"},
        {"joint": "RightHand", "xy": (150, 50), "kind": "target"},
        {"joint": "RightForeArm", "xy": (100, 250), "kind": "via"},
    ]
    overlay_png(out, width=200, height=300, marks=marks, bones_px=[], label_marks=False)
    pixels = read_png(out).astype(int)
    layout = overlay_layout(200, 300)
    for m in marks:
        u, v = (round(c) for c in layout.to_output(*m["xy"]))
        centre = pixels[v - 1 : v + 2, u - 1 : u + 2]
        assert (np.abs(centre - 255) > 40).any(), m


def rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[k : k + 2], 16) for k in (1, 3, 5)])


def test_overlay_marks_have_their_kinds_colour_at_their_centre(tmp_path: Path) -> None:
    marks = [
        {"joint": "Hips", "xy": (50, 50), "kind": "orient"},
        {"joint": "RightHand", "xy": (150, 60), "kind": "target"},
        {"joint": "RightForeArm", "xy": (100, 250), "kind": "via"},
    ]
    out = tmp_path / "marks.png"
    overlay_png(out, width=200, height=300, marks=marks, bones_px=[], label_marks=False)
    pixels = read_png(out).astype(int)
    layout = overlay_layout(200, 300)
    for m in marks:
        u, v = (round(c) for c in layout.to_output(*m["xy"]))
        assert np.abs(pixels[v, u] - rgb(MARK_STYLES[m["kind"]]["color"])).max() <= 12, m


def test_overlay_labels_write_the_joint_name_beside_its_mark(tmp_path: Path) -> None:
    marks = [{"joint": "LeftForeArm", "xy": (40, 150), "kind": "orient"}]
    layout = overlay_layout(200, 300)
    u, v = (round(c) for c in layout.to_output(40, 150))
    beside = np.s_[v - 20 : v, u + 10 : u + 80]  # right of and above the mark

    def dark_pixels(label_marks: bool) -> int:
        out = tmp_path / f"labels-{label_marks}.png"
        overlay_png(out, width=200, height=300, marks=marks, bones_px=[], label_marks=label_marks)
        return int((read_png(out)[beside].astype(int).sum(axis=-1) < 300).sum())

    assert dark_pixels(False) == 0
    assert dark_pixels(True) > 30


def test_overlay_layout_scales() -> None:
    small = overlay_layout(216, 475)
    assert 2.0 <= small.scale_x <= 3.0
    tiny = overlay_layout(50, 40)
    assert tiny.scale_x == pytest.approx(3.0)
    photo = overlay_layout(4000, 3000)
    assert photo.width_px <= 1300 and photo.scale_x < 1
    assert small.to_output(0, 0) == (0.0, small.top_px)
    with pytest.raises(ValueError):
        overlay_layout(0, 10)


def test_overlay_reads_other_formats_and_sizes(tmp_path: Path) -> None:
    picture = tmp_path / "frame.jpg"
    Image.new("RGB", (100, 80), (0, 0, 255)).save(picture)
    out = tmp_path / "overlay.png"
    # the picture is stretched over the request's 200x160 image frame
    overlay_png(out, width=200, height=160, image_path=picture, marks=[], bones_px=[])
    pixels = read_png(out).astype(int)
    layout = overlay_layout(200, 160)
    u, v = (round(c) for c in layout.to_output(100, 80))
    r, g, b = pixels[v, u]
    assert b > 200 and r < 60 and g < 60


def test_overlay_rejects_a_bad_mark_kind_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "overlay.png"
    with pytest.raises(ValueError, match="kind"):
        overlay_png(
            out, width=10, height=10, marks=[{"joint": "X", "xy": (1, 1), "kind": "elbow"}],
            bones_px=[],
        )  # fmt: skip
    assert list(tmp_path.iterdir()) == []


def test_a_failing_overlay_leaves_no_file(tmp_path: Path, monkeypatch) -> None:
    def broken_save(self, fp, *args, **kwargs):
        Path(fp).write_bytes(b"partial")  # as if half-written
        raise RuntimeError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    out = tmp_path / "overlay.png"
    with pytest.raises(RuntimeError, match="disk full"):
        overlay_png(out, width=50, height=50, marks=[], bones_px=[((1, 1), (40, 40))])
    assert list(tmp_path.iterdir()) == []


def test_a_failing_overlay_keeps_the_previous_file(tmp_path: Path, monkeypatch) -> None:
    out = tmp_path / "overlay.png"
    out.write_bytes(b"old")

    def broken_save(self, *args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(RuntimeError):
        overlay_png(out, width=50, height=50, marks=[], bones_px=[])
    assert out.read_bytes() == b"old"
    assert no_temp_files(tmp_path)


# --------------------------------------------------------------------------- views


def test_views_png(tmp_path: Path) -> None:
    positions, parents, names = skeleton_3d()
    out = tmp_path / "views.png"
    views_png(out, positions=positions, parents=parents, names=names, title="posed")
    pixels = read_png(out)
    h, w = pixels.shape[:2]
    assert 900 <= w <= 2000 and 350 <= h <= 900 and w > 2 * h  # three panels side by side
    colours = pixels.reshape(-1, 3).astype(int)
    # left side blue-ish and right side red-ish are both there
    assert ((colours[:, 2] > 150) & (colours[:, 0] < 80)).sum() > 50
    assert ((colours[:, 0] > 180) & (colours[:, 1] < 80) & (colours[:, 2] < 80)).sum() > 50
    assert no_temp_files(tmp_path)


def blue_runs(pixels: np.ndarray) -> list[tuple[int, int, int]]:
    """Groups of adjacent columns holding blue ink (pale or not): (first, last, darkest
    pixel's R+G+B), left to right."""
    p = pixels.astype(int)
    blue = p[..., 2] - p[..., 0] > 25
    brightness = np.where(blue, p.sum(axis=-1), 3 * 255)
    runs: list[tuple[int, int, int]] = []
    for x in np.flatnonzero(blue.any(axis=0)):
        if runs and x == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], x, runs[-1][2])
        else:
            runs.append((x, x, 0))
    return [(a, b, int(brightness[:, a : b + 1].min())) for a, b, _ in runs]


def test_views_draw_farther_bones_paler(tmp_path: Path) -> None:
    # two upright bones of the left side: A at x = -0.3, z = 0 and B at x = 0.3, z = 0.3.
    # From the side (viewer at -X) A is nearer; from the front (viewer at +Z) B is.
    positions = [[-0.3, 0.0, 0.0], [-0.3, 0.6, 0.0], [0.3, 0.0, 0.3], [0.3, 0.6, 0.3]]
    out = tmp_path / "depth.png"
    views_png(out, positions=positions, parents=[None, 0, None, 2], names=["LeftA"] * 2 + ["LeftB"] * 2)
    pixels = read_png(out)
    third = pixels.shape[1] // 3
    body = np.s_[int(0.15 * pixels.shape[0]) : int(0.8 * pixels.shape[0])]  # the panels, no legend
    front = blue_runs(pixels[body, :third])
    side = blue_runs(pixels[body, third : 2 * third])
    assert len(front) == 2 and len(side) == 2, (front, side)
    full = rgb(LEFT_COLOR).sum()
    # front: X to the right, so B is the right run, and nearer: drawn in the full colour
    assert abs(front[1][2] - full) < 40 and front[0][2] > full + 150
    # side: Z to the right, so A is the left run, and nearer
    assert abs(side[0][2] - full) < 40 and side[1][2] > full + 150


def test_views_without_names_and_with_minus_one_roots(tmp_path: Path) -> None:
    positions, parents, _ = skeleton_3d()
    out = tmp_path / "views.png"
    views_png(
        out,
        positions=positions.tolist(),
        parents=[-1 if p is None else p for p in parents],
    )
    read_png(out)


def test_views_of_a_single_joint(tmp_path: Path) -> None:
    out = tmp_path / "one.png"
    views_png(out, positions=[[0.0, 1.0, 0.0]], parents=[None])
    read_png(out)


@pytest.mark.parametrize(
    ("positions", "parents", "match"),
    [
        (np.zeros((3, 2)), [None, 0, 1], "positions"),
        (np.full((2, 3), np.nan), [None, 0], "finite"),
        (np.zeros((3, 3)), [None, 0], "parents"),
        (np.zeros((3, 3)), [None, 0, 7], r"parents\[2\]"),
        (np.zeros((3, 3)), [None, 0, 2], r"parents\[2\]"),  # its own parent
    ],
)
def test_views_reject_bad_input_and_write_nothing(tmp_path: Path, positions, parents, match) -> None:
    with pytest.raises(ValueError, match=match):
        views_png(tmp_path / "v.png", positions=positions, parents=parents)
    assert list(tmp_path.iterdir()) == []


def test_a_failing_views_render_leaves_no_file(tmp_path: Path, monkeypatch) -> None:
    positions, parents, names = skeleton_3d()

    def broken_save(self, *args, **kwargs):
        raise OSError("no space left")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OSError):
        views_png(tmp_path / "v.png", positions=positions, parents=parents, names=names)
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- atomic


def test_write_atomic_bytes_and_text(tmp_path: Path) -> None:
    out = tmp_path / "a.txt"
    write_atomic(out, b"one")
    assert out.read_bytes() == b"one"
    write_atomic(str(out), "tw\u00f6\n")
    assert out.read_bytes() == "tw\u00f6\n".encode()
    assert no_temp_files(tmp_path)
    with pytest.raises(TypeError):
        write_atomic(out, 3)  # type: ignore[arg-type]
    assert out.read_bytes() == "tw\u00f6\n".encode()


def test_atomic_path_success_and_failure(tmp_path: Path) -> None:
    out = tmp_path / "f.bin"
    with atomic_path(out) as tmp:
        assert Path(tmp).parent == tmp_path and Path(tmp) != out
        Path(tmp).write_bytes(b"new")
        assert not out.exists()
    assert out.read_bytes() == b"new"
    with pytest.raises(KeyError), atomic_path(out) as tmp:
        Path(tmp).write_bytes(b"half")
        raise KeyError("fail")
    assert out.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]


def test_atomic_file_has_ordinary_permissions(tmp_path: Path) -> None:
    out = tmp_path / "perm.txt"
    write_atomic(out, "x")
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_write_json_atomic(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    write_json_atomic(out, {"a": [1, 2.5], "b": np.float32(0.5), "c": np.arange(3)})
    text = out.read_text()
    assert text.endswith("\n") and '\n  "a": [' in text
    assert json.loads(text) == {"a": [1, 2.5], "b": 0.5, "c": [0, 1, 2]}
    with pytest.raises(ValueError):
        write_json_atomic(out, {"a": float("nan")})
    assert json.loads(out.read_text())["b"] == 0.5
    assert no_temp_files(tmp_path)
