"""Face marks turn the head: the nose, eyes and ears of a head turned by a known rotation,
projected, bring that rotation back; bad face marks are one-line input errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import sketchpose as sp
from sketchpose.actors.face import FACE_SITES

SITES = list(FACE_SITES)


def _request(turn: np.ndarray, with_face: bool = True) -> tuple[dict, Rotation]:
    """Marks of the default actor at rest, its head turned by the rotation vector ``turn``,
    seen from 20 deg to its left; and the head's true local rotation."""
    faced = sp.Actor.default().with_face_sites("head")
    local = np.array([j["rest_rotation"] for j in faced.joints])
    h = faced.index("Head")
    truth = Rotation.from_quat(local[h]) * Rotation.from_rotvec(turn)
    local[h] = truth.as_quat()
    p = Rotation.from_euler("Y", 20, degrees=True).apply(faced.forward(local)[0])

    def xy(n: str) -> list[float]:
        return [500 + 250 * p[faced.index(n), 0], 600 - 250 * p[faced.index(n), 1]]

    req = {
        "version": 1,
        "image": {"width": 1000, "height": 1000},
        "orient": [{"joint": m.joint, "xy": xy(m.joint)} for m in sp.demo_request().orient],
        "targets": [{"joint": t, "xy": xy(t)} for t in ("Head", "LeftHand", "RightHand")],
        "proportions": "actor",
    }
    if with_face:
        req["face"] = [{"joint": n, "xy": xy(n)} for n in SITES]
    return req, truth


@pytest.mark.parametrize("turn", [(0.0, -0.3, 0.0), (0.15, 0.25, 0.0), (0.0, 0.0, 0.12)])
def test_face_marks_bring_back_the_heads_turn(turn) -> None:
    actor = sp.Actor.default()
    req, truth = _request(np.array(turn))
    s = sp.pose(actor, req).solutions[0]
    head = Rotation.from_quat(s.local_rotations[actor.index("Head")])
    assert s.face_px is not None and s.face_px < 0.5
    assert np.degrees((head.inv() * truth).magnitude()) < 1.0
    assert s.names == actor.names  # the sites are the solve's own, not the answer's
    plain = sp.pose(actor, _request(np.array(turn), with_face=False)[0]).solutions[0]
    assert plain.face_px is None
    untouched = Rotation.from_quat(plain.local_rotations[actor.index("Head")])
    assert np.degrees((untouched.inv() * truth).magnitude()) > 5.0  # without them the head stays


def test_the_head_mark_stays_met_when_the_head_turns() -> None:
    actor = sp.Actor.default()
    req, _ = _request(np.array([0.0, 0.3, 0.0]))
    with_face = sp.pose(actor, req)
    without = sp.pose(actor, {k: v for k, v in req.items() if k != "face"})
    i = actor.index("Head")
    for a, b in zip(with_face.solutions, without.solutions, strict=True):
        np.testing.assert_allclose(a.positions[i], b.positions[i], atol=1e-12)


def test_bad_face_marks_name_their_field() -> None:
    actor = sp.Actor.default()
    req, _ = _request(np.zeros(3))
    with pytest.raises(sp.InputError) as e:
        sp.pose(actor, {**req, "face": [{"joint": "Nosee", "xy": [1.0, 1.0]}]})
    assert e.value.field == "face[0].joint" and "Nose" in str(e.value)
    with pytest.raises(sp.InputError) as e:  # a joint that is not a site on the head
        sp.pose(actor, {**req, "face": [{"joint": "LeftHand", "xy": [1.0, 1.0]}]})
    assert e.value.field == "face[0]"
    with pytest.raises(sp.InputError) as e:
        sp.pose(
            actor, {**req, "face": [{"joint": "Nose", "xy": [1.0, 1.0]}, {"joint": "Nose", "xy": [2.0, 2.0]}]}
        )
    assert e.value.field == "face[1].joint"
    with pytest.raises(sp.InputError) as e:
        sp.pose(actor, {**req, "face": [{"joint": "Nose", "xy": [5000.0, 1.0]}]})
    assert e.value.field == "face[0].xy"


def test_an_actor_without_a_head_cannot_take_face_marks() -> None:
    actor = sp.Actor.default()
    headless = sp.Actor(
        actor.joints, name="headless", roles={k: v for k, v in actor.roles.items() if v != "head"}
    )
    req, _ = _request(np.zeros(3))
    with pytest.raises(sp.InputError) as e:
        sp.pose(headless, req)
    assert e.value.field == "face" and "head" in str(e.value)
