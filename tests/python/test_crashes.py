"""Issue 13's crashes: each input the probe found a panic, a traceback or a stray warning
with is refused with one line naming its field, or handled within bounded memory."""

from __future__ import annotations

import contextlib
import json
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from PIL import Image
from support.glb import read_glb, write_glb

import sketchpose as sp
from sketchpose import _native, render
from sketchpose.request import MAX_IMAGE_SIDE_PX
from sketchpose.rigs import RigError

ROOT = Path(__file__).resolve().parents[2]
RIGS = ROOT / "testdata" / "rigs"
ROBOT = RIGS / "RobotExpressive.glb"
CLIP = RIGS / "cmu_jumping_jacks_excerpt_30fps.bvh"


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


def one_error_line(r: subprocess.CompletedProcess[str], field: str) -> str:
    """The failing command's only stderr line, which must name ``field``."""
    assert r.returncode == 2, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"sketchpose: error: {field}"), lines[0]
    return lines[0]


def scaled(demo_json: dict, image: float, marks: float) -> dict:
    d = json.loads(json.dumps(demo_json))
    d["image"] = {"width": image, "height": image}
    for m in d["orient"]:
        m["xy"] = [v * marks for v in m["xy"]]
    for t in d["targets"]:
        t["xy"] = [v * marks for v in t["xy"]]
        for v in t["via"]:
            v["xy"] = [c * marks for c in v["xy"]]
    return d


# ------------------------------------------------------------------ panics and bounds


def test_the_reported_panic_is_an_input_error(actor, demo_json) -> None:
    # Marks of about 1e290 px in a 1e300 px image panicked in choose_orientation.
    with pytest.raises(sp.RequestError) as e:
        sp.pose(actor, scaled(demo_json, 10**300, 1e288))
    assert e.value.field == "image.width"


def test_the_core_refuses_such_an_image_itself(actor) -> None:
    marks = [(actor.index(n), x * 1e288, y * 1e288) for n, x, y in _DEMO_TORSO]
    with pytest.raises(sp.InvalidNumberError) as e:
        _native.solve(actor.skeleton, image_size=(1e300, 1e300), orient=marks)
    assert e.value.field == "image.width"


@pytest.mark.parametrize("width", [10**19, 10**400, MAX_IMAGE_SIDE_PX + 1])
def test_an_image_too_large_is_a_request_error(actor, demo_json, width: int) -> None:
    d = json.loads(json.dumps(demo_json))
    d["image"]["width"] = width
    with pytest.raises(sp.RequestError) as e:
        sp.pose(actor, d)
    assert e.value.field == "image.width"
    assert str(MAX_IMAGE_SIDE_PX) in str(e.value)


def test_the_largest_image_poses(actor, demo_json) -> None:
    # The Python bound and the core's agree: the largest request Python accepts poses.
    result = sp.pose(actor, scaled(demo_json, MAX_IMAGE_SIDE_PX, MAX_IMAGE_SIDE_PX / 475))
    assert result.solutions


_DEMO_TORSO = [
    ("Hips", 92, 326),
    ("Neck", 113, 193),
    ("RightArm", 87, 198),
    ("LeftArm", 138, 189),
    ("RightUpLeg", 64, 328),
    ("LeftUpLeg", 120, 323),
]

_huge = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.builds(lambda m, e: m * 10.0**e, st.floats(-10, 10), st.integers(-300, 300)),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    scale=st.builds(lambda e: 10.0**e, st.integers(-300, 300)),
    wild=st.lists(st.one_of(st.none(), _huge), min_size=14, max_size=14),
    focal=st.one_of(st.none(), _huge),
    principal=st.one_of(st.none(), st.tuples(_huge, _huge)),
    view=st.integers(0, 2**64 - 1),
    solutions=st.integers(0, 2**64 - 1),
)
@example(scale=1e288, wild=[None] * 14, focal=None, principal=None, view=0, solutions=4).via("the probe")
def test_solve_raises_nothing_but_input_errors(actor, scale, wild, focal, principal, view, solutions) -> None:
    """Through the bindings, with numbers of any size: an answer or an ``InputError``,
    never a panic (a ``BaseException``) or another exception."""
    values = iter(wild)
    marks = []
    for name, x, y in _DEMO_TORSO:
        wx, wy = next(values), next(values)
        marks.append((actor.index(name), x * scale if wx is None else wx, y * scale if wy is None else wy))
    size = tuple(475 * scale if w is None else w for w in (next(values), next(values)))
    with contextlib.suppress(sp.InputError):
        _native.solve(
            actor.skeleton,
            image_size=size,
            orient=marks,
            targets=[(actor.index("RightHand"), 22 * scale, 250 * scale, [], None)],
            camera="weak-perspective" if focal is None else "perspective",
            focal_px=focal,
            principal_px=principal,
            solutions=solutions,
            view=view,
        )


# ------------------------------------------------------------------ pictures and overlays


def _png_claiming(width: int, height: int) -> bytes:
    """A tiny PNG whose header claims ``width`` x ``height`` pixels (one row of data)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(b"\0" * 64))
        + chunk(b"IEND", b"")
    )


def test_a_decompression_bomb_is_an_input_error_naming_image_path(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(_png_claiming(100_000, 100_000))
    assert 2 * Image.MAX_IMAGE_PIXELS < 100_000**2  # past Pillow's error limit
    with pytest.raises(sp.InputError) as e:
        render.overlay_png(tmp_path / "o.png", width=100, height=100, image_path=bomb, marks=[], bones_px=[])
    assert e.value.field == "image.path"


@given(width=st.integers(1, MAX_IMAGE_SIDE_PX), height=st.integers(1, MAX_IMAGE_SIDE_PX))
def test_the_overlay_is_bounded_whatever_the_image(width: int, height: int) -> None:
    layout = render.overlay_layout(width, height, title="t")
    assert max(layout.width_px, layout.height_px - layout.top_px) <= 3000
    assert min(layout.width_px, layout.height_px - layout.top_px) >= 1


def test_a_huge_image_renders_a_bounded_overlay(tmp_path: Path) -> None:
    # 200000 x 439815 ended in MemoryError (std::bad_alloc): its overlay was 50000 px wide.
    layout = render.overlay_layout(200_000, 439_815)
    assert layout.height_px - layout.top_px <= 3000  # checked first: today's code would not fit in memory
    out = tmp_path / "o.png"
    render.overlay_png(out, width=200_000, height=439_815, marks=[], bones_px=[])
    with Image.open(out) as im:
        assert max(im.size) <= 3000 + 200  # the header band above the picture


# ------------------------------------------------------------------ rigs


def _robot_with(tmp_path: Path, change) -> Path:
    doc, rest = read_glb(ROBOT.read_bytes())
    change(doc)
    path = tmp_path / "robot.glb"
    path.write_bytes(write_glb(doc, rest))
    return path


def test_a_null_gltf_node_is_a_rig_error(tmp_path: Path) -> None:
    path = _robot_with(tmp_path, lambda d: d["nodes"].append(None))
    with pytest.raises(RigError, match=r"nodes\[\d+\]: expected an object, got null"):
        sp.Actor.load(path)


@pytest.mark.parametrize("exponent", [160, 300])
def test_bvh_offsets_beyond_the_bound_name_the_joint_and_line(tmp_path: Path, exponent: int) -> None:
    lines = CLIP.read_text().splitlines()
    assert lines[15].split()[:1] == ["OFFSET"] and "LeftKnee" in lines[13]
    lines[15] = f"\t\t\t\tOFFSET 2.5e{exponent} -7.06484 0.00000"
    path = tmp_path / "far.bvh"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RigError, match=r"line 16: LeftKnee: OFFSET 2\.5e\+\d+ is beyond"):
        sp.Actor.load(path)


@pytest.mark.parametrize("exponent", [160, 300])
def test_glb_offsets_beyond_the_bound_name_the_joint(tmp_path: Path, exponent: int) -> None:
    path = _robot_with(tmp_path, lambda d: d["nodes"][8].update(translation=[10.0**exponent, 0, 0]))
    with pytest.raises(RigError, match=r"joint 'Hips': its offset .* is beyond"):
        sp.Actor.load(path)


# ------------------------------------------------------------------ the command line


def test_a_symlink_loop_as_image_path_is_one_line(tmp_path: Path, demo_json) -> None:
    (tmp_path / "loop.png").symlink_to("loop.png")
    d = json.loads(json.dumps(demo_json))
    d["image"]["path"] = "loop.png"
    (tmp_path / "req.json").write_text(json.dumps(d))
    one_error_line(run("pose", "req.json", "-o", "out", cwd=tmp_path), "image.path")


def test_a_symlink_loop_as_request_file_names_request(tmp_path: Path) -> None:
    (tmp_path / "loop.json").symlink_to("loop.json")
    one_error_line(run("pose", "loop.json", "-o", "out", cwd=tmp_path), "request")


def test_warnings_of_a_failing_load_are_not_printed(tmp_path: Path) -> None:
    # A rotation of 1e160 overflows NumPy's norm (a RuntimeWarning), and a scaled joint
    # then fails the load: only the error line may reach stderr.
    def change(d: dict) -> None:
        d["nodes"][3]["rotation"][1] = 1e160
        d["nodes"][17]["scale"] = [1, -1e300, 1]

    path = _robot_with(tmp_path, change)
    one_error_line(run("actor", str(path)), "actor")


def test_the_requests_bounds_are_the_cores() -> None:
    """The request model checks the core's bounds before the core does: the same numbers."""
    from sketchpose import _native
    from sketchpose.request import MARK_MARGIN

    assert (MARK_MARGIN, MAX_IMAGE_SIDE_PX) == (_native.MARK_MARGIN, _native.MAX_IMAGE_SIDE_PX)
