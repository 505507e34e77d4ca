"""One error family: every bad input is an InputError subclass that names its field, and
nothing else is: a defect is never reported as the user's mistake."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import pytest

import sketchpose as sp
from sketchpose import _native, errors
from sketchpose.cli import main


def demo(change) -> dict:
    d = sp.demo_request().to_json()
    change(d)
    return d


BAD_REQUESTS = [
    (lambda d: d["orient"][0].update(xy=[9999, 1]), sp.MarkOutsideImageError, "orient[0].xy"),
    (
        lambda d: d["orient"][1].update(joint=d["orient"][0]["joint"]),
        sp.DuplicateJointError,
        "orient[1].joint",
    ),
    (lambda d: d.update(orient=d["orient"][:3]), sp.TooFewMarksError, "orient"),
    (lambda d: d["orient"][1].update(joint="Hip"), sp.UnknownJointError, "orient[1].joint"),
    (lambda d: d["targets"][0].update(joint="Hips"), sp.BadTargetError, "targets[0].joint"),
    (lambda d: d["orient"][5].update(joint="LeftHand"), sp.NotRigidError, "orient[5].joint"),
    (lambda d: d.update(camera={"model": "perspective", "focal_px": -3}), sp.RequestError, "camera.focal_px"),
    (lambda d: d.update(solutions=0), sp.RequestError, "solutions"),
    (lambda d: d.update(version=2), sp.RequestError, "version"),
]


@pytest.mark.parametrize(("change", "kind", "field"), BAD_REQUESTS)
def test_each_bad_request_raises_its_own_class_under_input_error(actor, change, kind, field) -> None:
    with pytest.raises(kind) as info:
        sp.pose(actor, demo(change))
    assert type(info.value) is kind  # the specific class, not only a base
    assert isinstance(info.value, sp.InputError) and info.value.field == field
    assert str(info.value) == f"{field}: {info.value.problem}" and "\n" not in str(info.value)


def test_the_classes_form_one_family() -> None:
    assert issubclass(sp.RequestError, sp.InputError) and issubclass(sp.RigError, sp.InputError)
    for name in errors.__all__:
        kind = getattr(errors, name)
        if isinstance(kind, type):
            assert issubclass(kind, sp.InputError) and getattr(sp, name) is kind


def test_an_error_keeps_its_data_through_a_pickle() -> None:
    err = sp.MarkOutsideImageError("orient[0].xy", "outside")
    again = pickle.loads(pickle.dumps(err))
    assert type(again) is sp.MarkOutsideImageError and (again.field, again.problem) == (
        err.field,
        err.problem,
    )


def test_other_bad_inputs_are_input_errors(actor, tmp_path: Path) -> None:
    (tmp_path / "bad.bvh").write_text("HIERARCHY\nROOT a\n{\n")
    cases = [
        lambda: sp.Actor.load("robot.obj"),
        lambda: sp.Actor.load(tmp_path / "bad.bvh"),
        lambda: sp.Actor.load(tmp_path / "absent.bvh"),
        lambda: sp.Actor.default(stature_m=-1),
        lambda: sp.pose(actor, sp.demo_request(), view=7),
        lambda: sp.pose(actor, sp.demo_request(), view=2**70),
        lambda: sp.parse_request("{not json"),
        lambda: sp.Actor([{"name": "a"}]),
        lambda: actor.index("Tail"),
    ]
    for case in cases:
        with pytest.raises(sp.InputError) as info:
            case()
        assert info.value.field and str(info.value).startswith(f"{info.value.field}: ")


def test_a_defect_is_exit_1_not_the_users_mistake(monkeypatch, tmp_path: Path, capsys) -> None:
    request = tmp_path / "request.json"
    request.write_text(json.dumps(demo(lambda d: d["image"].pop("path"))))

    def broken(*args, **kwargs):
        raise ValueError("boom")  # what a NumPy or SciPy failure looks like

    monkeypatch.setattr(_native, "solve", broken)
    with pytest.raises(SystemExit) as info:
        main(["pose", str(request), "-o", str(tmp_path / "out")])
    assert info.value.code == 1
    err = capsys.readouterr().err
    assert "internal error: ValueError: boom" in err and "not in your input" in err
    log = Path(err.rsplit("traceback in ", 1)[1].strip().rstrip(")"))
    assert "Traceback" in log.read_text() and "boom" in log.read_text()
    assert not (tmp_path / "out").exists()


def test_bad_input_is_exit_2_with_one_line(tmp_path: Path, capsys) -> None:
    request = tmp_path / "request.json"
    request.write_text(json.dumps(demo(lambda d: d["orient"][0].update(xy=[9999, 1]))))
    with pytest.raises(SystemExit) as info:
        main(["pose", str(request), "-o", str(tmp_path / "out")])
    assert info.value.code == 2
    assert capsys.readouterr().err == (
        "sketchpose: error: orient[0].xy: (9999.0, 1.0) is outside the 216x475 image and its margin "
        "(half its width and height on each side)\n"
    )
