"""The version-1 request contract: parsing, error messages and their classes, round trips."""

from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.responses import check_response

from sketchpose.request import (
    Camera,
    Image,
    Mark,
    RequestError,
    Target,
    parse_request,
)

ORIENT = [
    ("Hips", (92, 326)),
    ("Spine1", (113, 193)),
    ("Neck", (124, 68)),
    ("RightArm", (87, 198)),
    ("LeftArm", (138, 189)),
    ("RightUpLeg", (64, 328)),
    ("LeftUpLeg", (120, 323)),
]
TARGETS = [
    ("RightHand", (22, 64), ("RightForeArm", (36, 152))),
    ("LeftHand", (198, 54), ("LeftForeArm", (185, 147))),
    ("RightFoot", (31, 467), ("RightLeg", (45, 393))),
    ("LeftFoot", (124, 458), ("LeftLeg", (124, 388))),
]


def char4() -> dict[str, Any]:
    """The char4 drawing's request (docs/request-v1.md's example)."""
    return {
        "version": 1,
        "actor": "default",
        "image": {"width": 216, "height": 475, "path": "char4/texture.png"},
        "camera": {"model": "weak-perspective"},
        "orient": [{"joint": j, "xy": list(xy)} for j, xy in ORIENT],
        "targets": [
            {"joint": j, "xy": list(xy), "via": [{"joint": vj, "xy": list(vxy)}]}
            for j, xy, (vj, vxy) in TARGETS
        ],
        "solutions": 4,
        "method": "posechain",
    }


def error_of(source: Any) -> RequestError:
    with pytest.raises(RequestError) as info:
        parse_request(source)
    err = info.value
    assert isinstance(err, ValueError)
    text = str(err)
    assert "\n" not in text
    assert text.startswith(f"{err.field}: "), text
    assert "pydantic" not in text and "errors.pydantic.dev" not in text
    return err


def mutated(change) -> dict[str, Any]:
    d = char4()
    change(d)
    return d


# --------------------------------------------------------------------------- valid


def test_char4_parses_with_the_given_values() -> None:
    r = parse_request(char4())
    assert r.version == 1
    assert r.image == Image(width=216, height=475, path="char4/texture.png")
    assert r.camera == Camera()
    assert r.camera.model == "weak-perspective"
    assert [m.joint for m in r.orient] == [j for j, _ in ORIENT]
    assert r.orient[0].xy == (92.0, 326.0)
    assert r.targets[0] == Target(
        joint="RightHand", xy=(22, 64), via=[Mark(joint="RightForeArm", xy=(36, 152))]
    )
    assert r.solutions == 4
    assert r.method == "posechain"


def test_defaults() -> None:
    d = {
        "version": 1,
        "image": {"width": 10, "height": 10},
        "orient": char4()["orient"],
    }
    for m in d["orient"]:
        m["xy"] = [1, 2]
    r = parse_request(d)
    assert r.actor == "default"
    assert r.camera.model == "weak-perspective"
    assert r.camera.focal_px is None and r.camera.principal_px is None
    assert r.targets == []
    assert r.solutions == 4
    assert r.method == "posechain"
    assert r.proportions is None
    # A weak-perspective picture is taken to be a drawing, a perspective one a photograph.
    assert r.proportions_used() == "drawing"
    photo = parse_request({**d, "camera": {"model": "perspective", "focal_px": 800}})
    assert photo.proportions_used() == "actor"
    assert parse_request({**d, "proportions": "actor"}).proportions_used() == "actor"


@pytest.mark.parametrize("kind", ["dict", "str", "bytes"])
def test_round_trip(kind: str) -> None:
    r = parse_request(char4())
    out = r.to_json()
    json.dumps(out, allow_nan=False)  # JSON-ready
    source = {"dict": out, "str": json.dumps(out), "bytes": json.dumps(out).encode()}[kind]
    assert parse_request(source) == r
    assert parse_request(source).to_json() == out


def test_round_trip_perspective_with_principal_point() -> None:
    d = mutated(
        lambda d: d.update(
            camera={
                "model": "perspective",
                "focal_px": 800.0,
                "principal_px": [100, 200],
            }
        )
    )
    r = parse_request(d)
    assert r.camera.focal_px == 800.0
    assert r.camera.principal_px == (100.0, 200.0)
    assert parse_request(r.to_json()) == r
    assert r.to_json()["camera"] == {
        "model": "perspective",
        "focal_px": 800.0,
        "principal_px": [100.0, 200.0],
    }


def test_marks_on_the_image_border_are_inside() -> None:
    d = mutated(lambda d: d["orient"][0].update(xy=[0, 0]))
    d["orient"][1]["xy"] = [216, 475]
    parse_request(d)


def test_a_utf8_bom_is_accepted() -> None:
    assert parse_request(b"\xef\xbb\xbf" + json.dumps(char4()).encode()) == parse_request(char4())


def test_models_are_immutable() -> None:
    r = parse_request(char4())
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        r.solutions = 8  # type: ignore[misc]
    assert r.model_copy(update={"solutions": 8}).solutions == 8


# --------------------------------------------------------------------------- errors

ERROR_CASES = [
    # (change, field, message or fragment)
    (lambda d: d.update(version=2), "version",
     "version: unsupported version 2; this sketchpose reads version 1"),
    (lambda d: d.update(version="1"), "version", "unsupported version '1'"),
    (lambda d: d.update(version=True), "version", "unsupported version true"),
    (lambda d: d.pop("version"), "version", "version: is required"),
    (lambda d: d.update(orient=d["orient"][:3]), "orient",
     "orient: at least 5 orientation marks are needed, got 3"),
    (lambda d: d.update(orient=[]), "orient", "got 0"),
    (lambda d: d.pop("orient"), "orient", "orient: is required"),
    (lambda d: d.update(orient={}), "orient", "must be a list"),
    (lambda d: d["orient"][2].update(xy=[400, 10]), "orient[2].xy",
     "orient[2].xy: (400.0, 10.0) is outside the 216x475 image and its margin (half its width and "
     "height on each side)"),
    (lambda d: d["orient"][2].update(xy=[10, -238]), "orient[2].xy", "outside the 216x475 image"),
    (lambda d: d["orient"][2].update(xy=[1, 2, 3]), "orient[2].xy", "must be [x, y]"),
    (lambda d: d["orient"][2].update(xy=[1]), "orient[2].xy", "must be [x, y]"),
    (lambda d: d["orient"][2].update(xy="1,2"), "orient[2].xy", "must be [x, y]"),
    (lambda d: d["orient"][2].update(xy=None), "orient[2].xy", "must be [x, y]"),
    (lambda d: d["orient"][2].update(xy=[1, "2"]), "orient[2].xy[1]", "must be a number"),
    (lambda d: d["orient"][2].update(xy=[1, True]), "orient[2].xy[1]", "must be a number"),
    (lambda d: d["orient"][2].update(xy=[math.nan, 2]), "orient[2].xy[0]", "finite"),
    (lambda d: d["orient"][2].update(xy=[1, math.inf]), "orient[2].xy[1]", "finite"),
    (lambda d: d["orient"][2].pop("xy"), "orient[2].xy", "is required"),
    (lambda d: d["orient"][2].update(joint=""), "orient[2].joint", "must not be empty"),
    (lambda d: d["orient"][2].update(joint=7), "orient[2].joint", "must be a string"),
    (lambda d: d["orient"][3].update(joint="Hips"), "orient[3].joint",
     "'Hips' is marked twice (also orient[0])"),
    (lambda d: d["orient"][2].update(via=[]), "orient[2].via", "unknown field"),
    (lambda d: d.update(camera={"model": "fisheye"}), "camera.model",
     ("camera.model: unknown camera model 'fisheye'; "
      "expected one of 'weak-perspective', 'perspective'")),
    (lambda d: d.update(camera={"model": "perspectve"}), "camera.model",
     "camera.model: unknown camera model 'perspectve'; did you mean 'perspective'?"),
    (lambda d: d.update(camera={"model": "perspective"}), "camera.focal_px", "is required"),
    (lambda d: d.update(camera={"model": "perspective", "focal_px": 0}), "camera.focal_px",
     "must be > 0"),
    (lambda d: d.update(camera={"model": "perspective", "focal_px": -5}), "camera.focal_px",
     "must be > 0"),
    (lambda d: d.update(camera={"focal_px": 800}), "camera.focal_px",
     "only used by the 'perspective' camera model"),
    (lambda d: d.update(camera={"principal_px": [1]}), "camera.principal_px", "must be [x, y]"),
    (lambda d: d.update(camera={"fov": 60}), "camera.fov", "unknown field"),
    (lambda d: d.update(camera="perspective"), "camera", "must be an object"),
    (lambda d: d.update(method="magic"), "method",
     "method: unknown method 'magic'; expected one of 'posechain', 'jacobian', 'closest-point', "
     "'closest-point-jacobian', 'ccd', 'fabrik'"),
    (lambda d: d.update(method="posechian"), "method",
     "method: unknown method 'posechian'; did you mean 'posechain'?"),
    (lambda d: d.update(method=3), "method", "method: unknown method 3; expected 'posechain', "),
    (lambda d: d.update(proportions="drawn"), "proportions",
     "proportions: unknown proportions 'drawn'; did you mean 'drawing'?"),
    (lambda d: d.update(proportions=3), "proportions",
     "unknown proportions 3; expected 'actor', 'drawing' or 'stretch'"),
    (lambda d: d.update(rank_by="beauty"), "rank_by",
     "rank_by: unknown ranking 'beauty'; expected one of 'plausibility', 'work'"),
    (lambda d: d.update(rank_by="Work"), "rank_by", "did you mean 'work'?"),
    (lambda d: d.update(rank_by=None), "rank_by", "rank_by: unknown ranking"),
    (lambda d: d.update(solutions=0), "solutions", "solutions: must be between 1 and 32, got 0"),
    (lambda d: d.update(solutions=33), "solutions", "must be between 1 and 32, got 33"),
    (lambda d: d.update(solutions=2.0), "solutions", "must be an integer"),
    (lambda d: d.update(solutions="4"), "solutions", "must be an integer"),
    (lambda d: d["image"].update(width=0), "image.width", "image.width: must be > 0"),
    (lambda d: d["image"].update(height=-3), "image.height", "image.height: must be > 0"),
    (lambda d: d["image"].update(width=216.5), "image.width", "must be an integer"),
    (lambda d: d["image"].pop("height"), "image.height", "is required"),
    (lambda d: d["image"].update(path=""), "image.path", "must not be empty"),
    (lambda d: d.pop("image"), "image", "image: is required"),
    (lambda d: d.update(actor=""), "actor", "must not be empty"),
    (lambda d: d.update(extra=1), "extra", "extra: unknown field"),
    (lambda d: d["targets"].append(copy.deepcopy(d["targets"][0])), "targets[4].joint",
     "'RightHand' has two targets (also targets[0])"),
    (lambda d: d["targets"][1].update(xy=[325, 3]), "targets[1].xy", "outside the 216x475 image"),
    (lambda d: d["targets"][2]["via"][0].update(xy=[3, 713]), "targets[2].via[0].xy",
     "outside the 216x475 image"),
    (lambda d: d["targets"][0]["via"].append({"joint": "RightForeArm", "xy": [1, 1]}),
     "targets[0].via[1].joint", "marked twice"),
    (lambda d: d["targets"][0]["via"].append({"joint": "RightHand", "xy": [1, 1]}),
     "targets[0].via[1].joint", "is the target itself"),
    (lambda d: d["targets"][0]["via"][0].pop("joint"), "targets[0].via[0].joint", "is required"),
    (lambda d: d["targets"][0].update(pole={"xy": [30, 100]}), "targets[0].pole",
     "give a pole or via marks, not both"),
    (lambda d: d["targets"][0].update(via=[], pole={"xy": [325, 100]}), "targets[0].pole.xy",
     "outside the 216x475 image"),
    (lambda d: d["targets"][0].update(via=[], pole={"xy": [30, 100], "joint": "RightForeArm"}),
     "targets[0].pole.joint", "unknown field"),
    (lambda d: d["targets"][0].update(via=[], pole={"xy": [30]}), "targets[0].pole.xy", "must be [x, y]"),
    (lambda d: d.update(targets=None), "targets", "must be a list"),
]  # fmt: skip


@pytest.mark.parametrize(("change", "field", "message"), ERROR_CASES)
@pytest.mark.parametrize("as_text", [False, True])
def test_error_names_the_field(change, field: str, message: str, as_text: bool) -> None:
    d = mutated(change)
    if as_text:  # NaN/inf become JSON's non-standard tokens, rejected too
        d = json.dumps(d)
    err = error_of(d)
    assert err.field == field
    assert message in str(err)
    assert str(err).startswith(f"{field}: ")


def test_the_version_is_reported_before_anything_else() -> None:
    d = mutated(lambda d: d.update(version=2, new_field={"x": 1}, orient=[]))
    assert str(error_of(d)) == "version: unsupported version 2; this sketchpose reads version 1"


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_json_nan_and_infinity_tokens_are_rejected(token: str) -> None:
    text = json.dumps(char4()).replace("[113, 193]", f"[113, {token}]")
    assert token in text
    err = error_of(text)
    assert err.field == "orient[1].xy[1]"
    assert "finite" in str(err)


def test_json_nan_token_in_an_unknown_place_is_still_rejected() -> None:
    text = json.dumps(char4())[:-1] + ', "extra": [NaN]}'
    err = error_of(text)
    assert err.field == "extra[0]"


def test_json_overflowing_number_is_rejected() -> None:
    text = json.dumps(char4()).replace("[113, 193]", "[113, 1e999]")
    assert error_of(text).field == "orient[1].xy[1]"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"version": 1,\n "image": {"width": 2,\n  "height" 3}}',
         "request: malformed JSON at line 3 column 12: Expecting ':' delimiter"),
        ("", "request: malformed JSON at line 1 column 1"),
        ("[1, 2]", "request: must be a JSON object, got a list"),
        ('"text"', "request: must be a JSON object, got a string"),
        ('{"version": 1, "version": 1}', "request: the key 'version' appears twice"),
        (b"\xff\xfe{}", "request: the JSON text is not valid UTF-8"),
        ("[" * 100_000, "request:"),
    ],
)  # fmt: skip
def test_malformed_json(text: str | bytes, message: str) -> None:
    err = error_of(text)
    assert err.field == "request"
    assert str(err).startswith(message)


def test_wrong_source_type() -> None:
    err = error_of(42)
    assert err.field == "request"


def test_a_parsed_request_passes_through() -> None:
    r = parse_request(char4())
    assert parse_request(r) is r


def test_an_unknown_joint_suggests_a_close_name(actor) -> None:
    import sketchpose as sp

    with pytest.raises(sp.UnknownJointError) as info:
        sp.pose(actor, mutated(lambda d: d["orient"][0].update(joint="Hip")))
    assert info.value.field == "orient[0].joint"
    assert str(info.value) == "orient[0].joint: unknown joint 'Hip'; did you mean 'Hips'?"
    with pytest.raises(
        sp.UnknownJointError, match=r"^targets\[3\]\.via\[0\]\.joint: unknown joint 'LeftLegg'"
    ):
        sp.pose(actor, mutated(lambda d: d["targets"][3]["via"][0].update(joint="LeftLegg")))


# --------------------------------------------------------------------------- hypothesis

image_sizes = st.tuples(st.integers(1, 5000), st.integers(1, 5000))


@st.composite
def request_with_marks(draw, outside: bool):
    w, h = draw(image_sizes)

    def inside_xy():
        # In the image or its margin: up to half its width and height outside it.
        return [
            draw(st.floats(-w / 2, 1.5 * w, allow_nan=False, allow_infinity=False)),
            draw(st.floats(-h / 2, 1.5 * h, allow_nan=False, allow_infinity=False)),
        ]

    n_orient = draw(st.integers(5, 9))
    n_targets = draw(st.integers(0, 3))
    d: dict[str, Any] = {
        "version": 1,
        "image": {"width": w, "height": h},
        "orient": [{"joint": f"O{i}", "xy": inside_xy()} for i in range(n_orient)],
        "targets": [
            {
                "joint": f"T{i}",
                "xy": inside_xy(),
                "via": [{"joint": f"T{i}V{k}", "xy": inside_xy()} for k in range(draw(st.integers(0, 2)))],
            }
            for i in range(n_targets)
        ],
    }  # fmt: skip
    if not outside:
        return d, None
    places = [(f"orient[{i}]", m) for i, m in enumerate(d["orient"])]
    for i, t in enumerate(d["targets"]):
        places.append((f"targets[{i}]", t))
        places += [(f"targets[{i}].via[{k}]", v) for k, v in enumerate(t["via"])]
    field, mark = draw(st.sampled_from(places))
    big = st.floats(1e-6, 1e9, allow_nan=False, allow_infinity=False)
    axis = draw(st.integers(0, 1))
    size = (w, h)[axis]
    low, high = -size / 2, 1.5 * size
    mark["xy"][axis] = draw(st.one_of(big.map(lambda e, lo=low: lo - e), big.map(lambda e, hi=high: hi + e)))
    if mark["xy"][axis] in (low, high):  # absorbed by rounding
        mark["xy"][axis] = -float(size)
    return d, f"{field}.xy"


@settings(max_examples=200, deadline=None)
@given(request_with_marks(outside=False))
def test_random_marks_inside_the_image_parse(case) -> None:
    d, _ = case
    r = parse_request(d)
    assert parse_request(r.to_json()) == r
    assert parse_request(json.dumps(r.to_json())) == r


@settings(max_examples=200, deadline=None)
@given(request_with_marks(outside=True))
def test_random_marks_outside_the_image_fail_naming_the_field(case) -> None:
    d, field = case
    err = error_of(d)
    assert err.field == field
    w, h = d["image"]["width"], d["image"]["height"]
    assert str(err).startswith(f"{field}: (")
    assert str(err).endswith(
        f"is outside the {w}x{h} image and its margin (half its width and height on each side)"
    )


@settings(max_examples=100, deadline=None)
@given(
    st.recursive(
        st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
        lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=6), kids, max_size=4),
        max_leaves=12,
    )
)  # fmt: skip
def test_arbitrary_values_raise_only_request_error(value) -> None:
    for source in (value, {"version": 1, "image": value, "orient": value}):
        try:
            parse_request(source)
        except RequestError as err:
            assert "\n" not in str(err)


# --------------------------------------------------------------------------- the docs

DOC = Path(__file__).resolve().parents[2] / "docs" / "request-v1.md"


def doc_json_blocks() -> list[Any]:
    blocks = re.findall(r"```json\n(.*?)```", DOC.read_text(encoding="utf-8"), re.DOTALL)
    return [json.loads(b) for b in blocks]


def test_the_docs_example_request_is_char4() -> None:
    request, _ = doc_json_blocks()
    assert parse_request(request) == parse_request(char4())


def test_the_docs_example_response_validates() -> None:
    _, response_example = doc_json_blocks()
    check_response(response_example)
    # it is shortened: one limb and five joints, so it does not answer the full request
    with pytest.raises(AssertionError):
        check_response(response_example, request=parse_request(char4()))
