"""The version-1 request contract: parsing, error messages, round trips; and the
response shape checker."""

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

from sketchpose.request import (
    RESPONSE_VERSION,
    Camera,
    Image,
    Mark,
    RequestError,
    Target,
    check_joints,
    parse_request,
    validate_response,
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
    assert r.principal_px == (108.0, 237.5)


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
    assert r.principal_px == (100.0, 200.0)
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
    (lambda d: d["orient"][2].update(xy=[300, 10]), "orient[2].xy",
     "orient[2].xy: (300.0, 10.0) is outside the 216x475 image"),
    (lambda d: d["orient"][2].update(xy=[10, -0.5]), "orient[2].xy", "outside the 216x475 image"),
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
      "expected 'weak-perspective' or 'perspective'")),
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
     "method: unknown method 'magic'; expected 'posechain', 'jacobian', 'closest-point', "
     "'closest-point-jacobian', 'ccd' or 'fabrik'"),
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
    (lambda d: d["targets"][1].update(xy=[217, 3]), "targets[1].xy", "outside the 216x475 image"),
    (lambda d: d["targets"][2]["via"][0].update(xy=[3, 476]), "targets[2].via[0].xy",
     "outside the 216x475 image"),
    (lambda d: d["targets"][0]["via"].append({"joint": "RightForeArm", "xy": [1, 1]}),
     "targets[0].via[1].joint", "marked twice"),
    (lambda d: d["targets"][0]["via"].append({"joint": "RightHand", "xy": [1, 1]}),
     "targets[0].via[1].joint", "is the target itself"),
    (lambda d: d["targets"][0]["via"][0].pop("joint"), "targets[0].via[0].joint", "is required"),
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


def test_check_joints_suggests_a_close_name() -> None:
    r = parse_request(mutated(lambda d: d["orient"][0].update(joint="Hip")))
    names = [j for j, _ in ORIENT] + [j for j, _, _ in TARGETS] + [v for *_, (v, _) in TARGETS]
    with pytest.raises(RequestError) as info:
        check_joints(r, names)
    assert info.value.field == "orient[0].joint"
    assert "did you mean 'Hips'?" in str(info.value)
    check_joints(parse_request(char4()), names)
    with pytest.raises(RequestError, match=r"^targets\[3\]\.via\[0\]\.joint: "):
        check_joints(parse_request(char4()), [n for n in names if n != "LeftLeg"])


# --------------------------------------------------------------------------- hypothesis

image_sizes = st.tuples(st.integers(1, 5000), st.integers(1, 5000))


@st.composite
def request_with_marks(draw, outside: bool):
    w, h = draw(image_sizes)

    def inside_xy():
        return [
            draw(st.floats(0, w, allow_nan=False, allow_infinity=False)),
            draw(st.floats(0, h, allow_nan=False, allow_infinity=False)),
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
    limit = (w, h)[axis]
    mark["xy"][axis] = draw(st.one_of(big.map(lambda e: -e), big.map(lambda e, lim=limit: lim + e)))
    if mark["xy"][axis] == limit or mark["xy"][axis] == 0:  # absorbed by rounding
        mark["xy"][axis] = -1.0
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
    assert str(err).endswith(f"is outside the {w}x{h} image")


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


# --------------------------------------------------------------------------- responses


def quat(x: float = 0.0, y: float = 0.0, z: float = 0.0, w: float = 1.0) -> list[float]:
    return [x, y, z, w]


def orientation(nested: bool = False) -> dict[str, Any]:
    o: dict[str, Any] = {
        "camera": {
            "model": "weak-perspective",
            "P": [[250.0, 0, 0, 108.0], [0, -250.0, 0, 237.5], [0, 0, 0, 1.0]],
            "principal_px": [108.0, 237.5],
            "scale_px_per_m": 250.0,
        },
        "root": {
            "rotation": quat(0, math.sin(0.2), 0, math.cos(0.2)),
            "translation": [0, -1, 0],
        },
        "residual_px": 2.5,
        "residuals_px": [1.0, 2.0, 3.0, 2.0, 3.0, 3.0, 2.5],
    }
    if not nested:
        o["alternatives"] = [orientation(nested=True)]
    return o


def response() -> dict[str, Any]:
    joints = {
        name: {
            "local_rotation": quat(),
            "world_rotation": quat(),
            "position": [0.0, 1.0, 0.0],
        }
        for name in [j for j, _ in ORIENT] + [n for t in TARGETS for n in (t[0], t[2][0])]
    }
    limb_solution = {
        "work_j": 1.5,
        "net_potential_j": 0.5,
        "error_px": 0.4,
        "converged": True,
        "iterations": 3,
        "time_us": 12,
    }
    return {
        "version": RESPONSE_VERSION,
        "orientation": orientation(),
        "solutions": [
            {"rank": r, "work_j": 1.5 * r, "net_potential_j": -0.5, "converged": True, "error_px": 0.4,
             "iterations": 3, "time_us": 12.5, "limbs": {"RightHand": r}, "joints": joints}
            for r in (1, 2)
        ],
        "limbs": [
            {"target": "RightHand", "chain": ["RightArm", "RightForeArm", "RightHand"],
             "solutions": [dict(limb_solution, rank=1), dict(limb_solution, rank=2, work_j=3.0)]}
        ],
    }  # fmt: skip


def test_a_good_response_validates() -> None:
    validate_response(response())
    d = response()
    d["limbs"] = []
    for s in d["solutions"]:
        s["limbs"] = {}
    validate_response(d)


def test_a_perspective_response_validates() -> None:
    d = response()
    d["orientation"]["camera"] = {
        "model": "perspective",
        "P": [[800.0, 0, -108.0, 0], [0, -800.0, -237.5, 0], [0, 0, -1.0, 0]],
        "focal_px": 800.0,
        "principal_px": [108.0, 237.5],
    }
    validate_response(d)


BAD_RESPONSES = [
    (lambda d: d.update(version=2), "version"),
    (lambda d: d.pop("limbs"), "response.limbs"),
    (lambda d: d.update(extra=1), "response.extra"),
    (lambda d: d["orientation"]["camera"]["P"].pop(), "orientation.camera.P"),
    (lambda d: d["orientation"]["camera"]["P"][1].pop(), "orientation.camera.P[1]"),
    (lambda d: d["orientation"]["camera"]["P"][2].__setitem__(2, 0.5), "orientation.camera.P[2]"),
    (lambda d: d["orientation"]["camera"].update(model="fisheye"), "orientation.camera.model"),
    (lambda d: d["orientation"]["camera"].update(model="perspective"), "orientation.camera.focal_px"),
    (lambda d: d["orientation"]["camera"].update(focal_px=3.0), "orientation.camera.focal_px"),
    (lambda d: d["orientation"]["root"].update(rotation=[0, 0, 0, 2]), "orientation.root.rotation"),
    (lambda d: d["orientation"]["root"].update(translation=[0, 0]), "orientation.root.translation"),
    (lambda d: d["orientation"].update(residual_px=math.nan), "orientation.residual_px"),
    (lambda d: d["orientation"]["residuals_px"].__setitem__(1, -1), "orientation.residuals_px[1]"),
    (lambda d: d["orientation"]["alternatives"][0].update(alternatives=[]),
     "orientation.alternatives[0].alternatives"),
    (lambda d: d["orientation"]["alternatives"][0]["root"].pop("rotation"),
     "orientation.alternatives[0].root.rotation"),
    (lambda d: d.update(solutions=[]), "solutions"),
    (lambda d: d["solutions"][1].update(rank=3), "solutions[1].rank"),
    (lambda d: d["solutions"][1].update(work_j=0.1), "solutions[1].work_j"),
    (lambda d: d["solutions"][0].update(converged=1), "solutions[0].converged"),
    (lambda d: d["solutions"][0].update(iterations=1.5), "solutions[0].iterations"),
    (lambda d: d["solutions"][0].update(time_us="fast"), "solutions[0].time_us"),
    (lambda d: d["solutions"][0]["limbs"].update(LeftHand=1), "solutions[0].limbs.LeftHand"),
    (lambda d: d["solutions"][0].update(limbs={"RightHand": 3}), "solutions[0].limbs.RightHand"),
    (lambda d: d["solutions"][0].update(joints={}), "solutions[0].joints"),
    (lambda d: d["solutions"][0]["joints"].update(Hips={"position": [0, 0, 0]}),
     "solutions[0].joints.Hips.local_rotation"),
    (lambda d: d["solutions"][0]["joints"].update(
        Hips=dict(d["solutions"][0]["joints"]["Hips"], world_rotation=[0, 0, 1])),
     "solutions[0].joints.Hips.world_rotation"),
    (lambda d: d["limbs"][0].update(chain=["RightArm"]), "limbs[0].chain"),
    (lambda d: d["limbs"][0]["solutions"][1].update(rank=1), "limbs[0].solutions[1].rank"),
    (lambda d: d["limbs"][0]["solutions"][0].pop("time_us"), "limbs[0].solutions[0].time_us"),
    (lambda d: d["limbs"].append(copy.deepcopy(d["limbs"][0])), "limbs[1].target"),
]  # fmt: skip


@pytest.mark.parametrize(("change", "field"), BAD_RESPONSES)
def test_a_bad_response_names_the_field(change, field: str) -> None:
    d = response()
    change(d)
    with pytest.raises(ValueError) as info:
        validate_response(d)
    assert str(info.value).startswith(f"{field}: "), str(info.value)


def test_a_response_is_checked_against_its_request() -> None:
    d = response()
    r = parse_request(char4())
    with pytest.raises(ValueError, match=r"^limbs: "):
        validate_response(d, request=r)
    r1 = r.model_copy(update={"targets": r.targets[:1]})
    validate_response(d, request=r1)
    with pytest.raises(ValueError, match=r"^solutions\[0\]\.joints: .*'Neck'"):
        dd = copy.deepcopy(d)
        for s in dd["solutions"]:
            s["joints"] = {k: v for k, v in s["joints"].items() if k != "Neck"}
        validate_response(dd, request=r1)
    with pytest.raises(ValueError, match=r"^solutions: "):
        validate_response(d, request=r1.model_copy(update={"solutions": 1}))
    d["orientation"]["residuals_px"].pop()
    with pytest.raises(ValueError, match=r"^orientation\.residuals_px: "):
        validate_response(d, request=r1)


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
    validate_response(response_example)
    # it is shortened: one limb and five joints, so it does not answer the full request
    with pytest.raises(ValueError):
        validate_response(response_example, request=parse_request(char4()))
