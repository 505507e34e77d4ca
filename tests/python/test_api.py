"""The Python API against properties that follow from the maths, computed here
independently of the core (NumPy quaternion algebra, the camera formulas of
docs/conventions.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.responses import check_response

import sketchpose as sp

G = 9.80665
TORSO = ["Hips", "Neck", "LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg", "Spine1"]


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotates vectors ``v`` (..., 3) by unit quaternions ``q`` (..., 4) ``[x, y, z, w]``."""
    u, w = q[..., :3], q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def axis_angle(axis, angle) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.array([*(a * math.sin(angle / 2)), math.cos(angle / 2)])


@pytest.fixture(scope="module", params=["actor", "drawing"])
def demo_result(actor, request):
    return sp.pose(actor, sp.demo_request().model_copy(update={"proportions": request.param}))


def scaled_segments(actor, result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The offsets, segment centres of mass and rest positions of the actor whose bones
    carry ``result.bone_scales``: each named joint's offset times its factor, a segment's
    centre of mass moved with its one bone, positions by forward kinematics from them."""
    scale = np.array([result.bone_scales.get(n, 1.0) for n in actor.names])
    offsets = np.array([j["offset"] for j in actor.joints]) * scale[:, None]
    com_local = np.array([j["com_local"] for j in actor.joints])
    children = [sum(1 for p in actor.parents if p == i) for i in range(len(actor.parents))]
    _, rest_rot = actor.forward()
    rest_pos = np.zeros_like(offsets)
    for i, p in enumerate(actor.parents):
        if p is None:
            rest_pos[i] = offsets[i]
        else:
            rest_pos[i] = rest_pos[p] + rotate(rest_rot[p], offsets[i])
            if children[p] == 1:
                com_local[p] = com_local[p] * scale[i]
    return offsets, com_local, rest_pos


def test_only_a_drawing_scales_bones_and_within_the_bounds(demo_result):
    scales = demo_result.bone_scales
    if demo_result.proportions == "actor":
        assert scales == {}
    else:
        assert scales, "the demo's limbs are not drawn at the actor's lengths"
        assert all(0.6 <= f <= 1.4 for f in scales.values())
        limbs = {j for limb in demo_result.limbs for j in limb.chain[1:]}
        assert set(scales) <= limbs, "only limb bones are scaled"


def test_demo_response_follows_the_contract(demo_result):
    req = sp.demo_request()
    check_response(demo_result.to_json(), req)
    assert [s.rank for s in demo_result.solutions] == list(range(1, len(demo_result.solutions) + 1))
    assert len(demo_result.limbs) == len(req.targets)


@pytest.mark.parametrize("rank_by", ["plausibility", "work"])
def test_each_ranking_follows_the_contract_and_orders_by_its_own_key(actor, rank_by):
    req = sp.demo_request().model_copy(update={"rank_by": rank_by, "solutions": 6})
    result = sp.pose(actor, req)
    check_response(result.to_json(), req)
    for s in result.solutions:
        p = s.plausibility
        assert min(p.balance_j, p.intersection_j, p.comfort_j, p.prior_j) >= 0.0
        assert p.score_j == pytest.approx(s.work_j + p.balance_j + p.intersection_j + p.comfort_j + p.prior_j)
    cost = [s.plausibility.score_j if rank_by == "plausibility" else s.work_j for s in result.solutions]
    best = min(s.error_px for s in result.solutions)
    fits = [s.error_px <= best + max(1.0, 0.1 * best) for s in result.solutions]
    fitting = [c for c, fit in zip(cost, fits, strict=True) if fit]
    assert fitting == sorted(fitting)


def test_ranked_by_work_the_first_solution_is_each_limbs_least_work(actor):
    # The paper's ranking: each limb's own least-work alternative (all of the demo's fit).
    result = sp.pose(actor, sp.demo_request().model_copy(update={"rank_by": "work"}))
    first = result.solutions[0]
    assert set(first.limbs.values()) == {1}
    assert first.work_j == pytest.approx(sum(limb.solutions[0].work_j for limb in result.limbs), rel=1e-12)


def test_a_response_ranked_out_of_its_order_or_with_a_wrong_score_is_refused(actor):
    from pydantic import ValidationError

    # The actor's proportions and a rigid torso: a drawing's scaled limbs lie in the picture
    # plane, and the bent torso lets the demo's limbs reach their marks one way only.
    update = {"proportions": "actor", "torso": "rigid"}
    body = sp.pose(actor, sp.demo_request().model_copy(update=update)).to_json()
    assert body["rank_by"] == "plausibility" and len(body["solutions"]) >= 2
    wrong_score = {**body, "solutions": [dict(s) for s in body["solutions"]]}
    wrong_score["solutions"][0]["plausibility"] = {**body["solutions"][0]["plausibility"], "score_j": 0.0}
    with pytest.raises(ValidationError, match="score_j must be work_j plus its terms"):
        check_response(wrong_score)
    # The second solution made far more plausible than the first: out of order.
    second = dict(body["solutions"][1])
    terms = {"balance_j": 0.0, "intersection_j": 0.0, "comfort_j": 0.0}
    second["plausibility"] = {**terms, "score_j": second["work_j"]}
    first = dict(body["solutions"][0])
    first["plausibility"] = {**terms, "comfort_j": 1e6, "score_j": first["work_j"] + 1e6}
    out_of_order = {**body, "solutions": [first, second, *body["solutions"][2:]]}
    if second["error_px"] <= min(s["error_px"] for s in body["solutions"]) + 1.0:
        with pytest.raises(ValidationError, match="ranked after a worse one"):
            check_response(out_of_order)


def test_an_unknown_ranking_in_the_native_call_names_its_field(actor):
    req = sp.demo_request()
    with pytest.raises(sp.InputError) as e:
        sp._native.solve(
            actor.skeleton,
            image_size=(float(req.image.width), float(req.image.height)),
            orient=[(actor.index(m.joint), m.xy[0], m.xy[1]) for m in req.orient],
            rank_by="beauty",
        )
    assert e.value.field == "rank_by"


@pytest.mark.parametrize("proportions", ["actor", "drawing"])
def test_work_equals_the_work_recomputed_from_positions_and_segments(actor, proportions):
    # The rigid torso: the limbs start from the rest pose the orientation places (with a
    # flexible torso they start from the bent one, which the response does not list).
    update = {"torso": "rigid", "proportions": proportions}
    demo_result = sp.pose(actor, sp.demo_request().model_copy(update=update))
    o = demo_result.orientation
    _, rest_rot = actor.forward()
    _, com_local, rest_pos = scaled_segments(actor, demo_result)
    masses = np.array([j["mass_kg"] for j in actor.joints])
    # Start: the rest pose placed by W' = R W + t.
    start_com = rotate(o.rotation, rest_pos + rotate(rest_rot, com_local)) + o.translation
    for s in demo_result.solutions:
        end_com = s.positions + rotate(s.world_rotations, com_local)
        dh = end_com[:, 1] - start_com[:, 1]
        assert s.work_j == pytest.approx(float(np.sum(masses * G * np.abs(dh))), rel=1e-9, abs=1e-9)
        assert s.net_potential_j == pytest.approx(float(np.sum(masses * G * dh)), rel=1e-9, abs=1e-9)


def test_bone_lengths_are_preserved_and_rotations_are_unit(actor, demo_result):
    """The actor's lengths, or in a drawing exactly the rest lengths times the factors."""
    offsets, _, _ = scaled_segments(actor, demo_result)
    for s in demo_result.solutions:
        for i, p in enumerate(actor.parents):
            if p is not None:
                length = np.linalg.norm(offsets[i])
                assert np.linalg.norm(s.positions[i] - s.positions[p]) == pytest.approx(length, rel=1e-9)
        np.testing.assert_allclose(np.linalg.norm(s.world_rotations, axis=1), 1.0, atol=1e-12)


def test_world_rotations_compose_from_local_ones(actor, demo_result):
    """world = parent.world * local, checked with an independent quaternion product."""

    def mul(a, b):
        (x1, y1, z1, w1), (x2, y2, z2, w2) = a, b
        return np.array(
            [
                w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
                w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            ]
        )

    joints = demo_result.to_json()["solutions"][0]["joints"]
    for i, name in enumerate(actor.names):
        p = actor.parents[i]
        if p is None:
            continue
        expected = mul(
            np.array(joints[actor.names[p]]["world_rotation"]), np.array(joints[name]["local_rotation"])
        )
        got = np.array(joints[name]["world_rotation"])
        assert min(np.abs(expected - got).max(), np.abs(expected + got).max()) < 1e-9


def test_end_effectors_land_on_their_marks_for_a_synthetic_pose(actor):
    """Project a posed actor with a known camera; the first solution reprojects its targets."""
    locals_ = np.tile([0.0, 0.0, 0.0, 1.0], (len(actor), 1))
    # Bend the elbows and knees within their hinge ranges, raise the arms a little.
    for name, axis, angle in [
        ("LeftForeArm", [0, -1, 0], 0.8),
        ("RightForeArm", [0, 1, 0], 0.5),
        ("LeftLeg", [1, 0, 0], 0.6),
        ("RightLeg", [1, 0, 0], 0.3),
        ("LeftArm", [0, 0, 1], 0.4),
        ("RightArm", [0, 0, -1], 0.7),
    ]:
        locals_[actor.index(name)] = axis_angle(axis, angle)
    R = axis_angle([0.3, 1.0, 0.1], 0.5)
    pos, _ = actor.forward(locals_, R, [0.0, -1.0, 0.0])
    s, cx, cy = 200.0, 250.0, 260.0
    px = np.column_stack([cx + s * pos[:, 0], cy - s * pos[:, 1]])
    req = {
        "version": 1,
        "image": {"width": 500, "height": 520},
        "orient": [{"joint": j, "xy": px[actor.index(j)].tolist()} for j in TORSO],
        "targets": [
            {"joint": j, "xy": px[actor.index(j)].tolist()}
            for j in ("LeftHand", "RightHand", "LeftFoot", "RightFoot")
        ],
    }
    result = sp.pose(actor, req)
    assert result.orientation.residual_px < 0.5
    best = result.solutions[0]
    assert best.converged
    projected = result.orientation.project(best.positions)
    for t in req["targets"]:
        assert np.linalg.norm(projected[actor.index(t["joint"])] - t["xy"]) < 0.5


@pytest.mark.parametrize("camera", ["weak-perspective", "perspective"])
def test_orientation_round_trip(actor, camera):
    rng = np.random.default_rng(1)
    rest_pos, _ = actor.forward()
    tested = 0
    for _ in range(40):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        centre = rest_pos[actor.index("Spine1")]
        depth = 0.0 if camera == "weak-perspective" else -4.0
        t = np.array([0.0, 0.0, depth]) - rotate(q, centre)
        world = rotate(q, rest_pos) + t
        cx, cy, f, s = 400.0, 400.0, 1000.0, 250.0
        if camera == "weak-perspective":
            px = np.column_stack([cx + s * world[:, 0], cy - s * world[:, 1]])
        else:
            px = np.column_stack([cx + f * world[:, 0] / -world[:, 2], cy - f * world[:, 1] / -world[:, 2]])
        marks = {j: tuple(px[actor.index(j)]) for j in TORSO}
        try:
            found = sp.orient(
                actor,
                marks,
                image_size=(800, 800),
                camera=camera,
                focal_px=f if camera == "perspective" else None,
            )
        except sp.DegenerateMarksError:
            continue  # an edge-on torso: its marks lie on a line
        tested += 1
        errors = [2 * math.degrees(math.acos(min(1.0, abs(float(np.dot(o.rotation, q)))))) for o in found]
        assert min(errors) < 0.5
        assert max(found[0].residuals_px) < 0.5
    assert tested >= 30


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 640), st.floats(0, 480)), min_size=5, max_size=7))
def test_any_marks_give_a_result_or_an_input_error(actor, points):
    """Bindings never crash: arbitrary finite marks either pose or raise a ValueError."""
    req = {
        "version": 1,
        "image": {"width": 640, "height": 480},
        "orient": [{"joint": j, "xy": list(p)} for j, p in zip(TORSO, points, strict=False)],
        "targets": [{"joint": "LeftHand", "xy": [320.0, 100.0]}],
    }
    try:
        result = sp.pose(actor, req)
    except ValueError as e:
        assert isinstance(e, sp.InputError | sp.RequestError)
        assert "\n" not in str(e)
        return
    assert result.solutions
    for s in result.solutions:
        assert s.work_j >= 0
        np.testing.assert_allclose(np.linalg.norm(s.local_rotations, axis=1), 1.0, atol=1e-9)


def _req(**changes):
    base = {
        "version": 1,
        "image": {"width": 216, "height": 475},
        "orient": [
            {"joint": "Hips", "xy": [92, 326]},
            {"joint": "Neck", "xy": [113, 193]},
            {"joint": "RightArm", "xy": [87, 198]},
            {"joint": "LeftArm", "xy": [138, 189]},
            {"joint": "RightUpLeg", "xy": [64, 328]},
            {"joint": "LeftUpLeg", "xy": [120, 323]},
        ],
        "targets": [
            {"joint": "LeftHand", "xy": [198, 54], "via": [{"joint": "LeftForeArm", "xy": [185, 147]}]}
        ],
    }
    base.update(changes)
    return base


BAD = {
    "too few orient marks": (_req(orient=_req()["orient"][:4]), "orient"),
    "unknown joint": (
        _req(orient=[*_req()["orient"][:5], {"joint": "Tail", "xy": [10, 10]}]),
        "orient[5].joint",
    ),
    "non-rigid orient joint": (
        _req(orient=[*_req()["orient"][:5], {"joint": "LeftHand", "xy": [10, 10]}]),
        "orient[5].joint",
    ),
    "coincident marks": (
        _req(orient=[*_req()["orient"][:5], {"joint": "Spine1", "xy": [92, 326]}]),
        "orient[5]",
    ),
    "collinear marks": (
        _req(orient=[{"joint": j, "xy": [10 + 20 * i, 20 + 40 * i]} for i, j in enumerate(TORSO[:6])]),
        "orient",
    ),
    "mark outside the image": (_req(targets=[{"joint": "LeftHand", "xy": [400, 54]}]), "targets[0].xy"),
    "zero image size": (_req(image={"width": 0, "height": 475}), "image.width"),
    "unknown method": (_req(method="magic"), "method"),
    "unknown camera model": (_req(camera={"model": "fisheye"}), "camera.model"),
    "wrong version": (_req(version=2), "version"),
    "via not on the limb": (
        _req(
            targets=[{"joint": "LeftHand", "xy": [198, 54], "via": [{"joint": "RightLeg", "xy": [45, 393]}]}]
        ),
        "targets[0].via[0].joint",
    ),
    "overlapping targets": (
        _req(targets=[{"joint": "LeftHand", "xy": [198, 54]}, {"joint": "LeftForeArm", "xy": [185, 147]}]),
        "targets[1].joint",
    ),
    "torso joint as target": (_req(targets=[{"joint": "Hips", "xy": [100, 300]}]), "targets[0].joint"),
    "pole on a limb without a middle joint": (
        _req(targets=[{"joint": "Head", "xy": [110, 150], "pole": {"xy": [120, 140]}}]),
        "targets[0].pole",
    ),
    "pole beside via marks": (
        _req(
            targets=[
                {
                    "joint": "LeftHand",
                    "xy": [198, 54],
                    "via": [{"joint": "LeftForeArm", "xy": [185, 147]}],
                    "pole": {"xy": [150, 100]},
                }
            ]
        ),
        "targets[0].pole",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_names_the_field(actor, name):
    request, field = BAD[name]
    with pytest.raises(ValueError) as info:
        sp.pose(actor, request)
    assert isinstance(info.value, sp.InputError | sp.RequestError)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(field), message
    assert getattr(info.value, "field", None) == field


def test_nan_in_json_text_is_rejected(actor):
    text = (
        '{"version": 1, "image": {"width": 10, "height": 10}, "orient": [{"joint": "Hips", "xy": [NaN, 1]}]}'
    )
    with pytest.raises(ValueError, match="orient"):
        sp.pose(actor, text)


def test_actor_json_rest_positions_follow_offsets(actor):
    d = actor.to_json()
    by_name = {j["name"]: j for j in d["joints"]}
    for j in d["joints"]:
        expected = np.zeros(3)
        name = j["name"]
        while name is not None:  # rest rotations are identity for the default actor
            expected += by_name[name]["offset"]
            name = by_name[name]["parent"]
        np.testing.assert_allclose(j["rest_position"], expected, atol=1e-12)
    assert d["mass_kg"] == pytest.approx(73.0)


def test_actor_scales_with_stature_and_mass():
    small, big = sp.Actor.default(1.5, 50.0), sp.Actor.default(2.0, 90.0)
    ratio = np.linalg.norm(big.rest_positions()[big.index("Head")]) / np.linalg.norm(
        small.rest_positions()[small.index("Head")]
    )
    assert ratio == pytest.approx(2.0 / 1.5, rel=1e-9)
    assert big.mass_kg == pytest.approx(90.0)
    with pytest.raises(ValueError):
        sp.Actor.default(-1.0)


@pytest.mark.parametrize(
    "limb", [("LeftArm", "LeftForeArm", "LeftHand"), ("RightUpLeg", "RightLeg", "RightFoot")]
)
def test_a_pole_puts_the_middle_joint_on_its_side_of_the_limb_in_the_picture(actor, limb):
    # The demo's torso and one limb, its end marked 80 % of the way from its root's mark
    # so that the actor reaches it bent; the pole 30 px either side of the line from the
    # root's to the end's pixel (as the plain request poses them).
    root, middle, end = limb
    demo = sp.demo_request().to_json()
    at = np.array(next(m["xy"] for m in demo["orient"] if m["joint"] == root), float)
    mark = np.array(next(t["xy"] for t in demo["targets"] if t["joint"] == end), float)
    target = {"joint": end, "xy": (at + 0.8 * (mark - at)).tolist()}

    def posed(pole):
        req = dict(demo, targets=[target | ({} if pole is None else {"pole": {"xy": pole}})])
        result = sp.pose(actor, req)
        best = result.solutions[0]
        pixels = result.orientation.project(best.positions[[actor.index(j) for j in limb]])
        return best, pixels

    plain, (a, _, b) = posed(None)
    along = (b - a) / np.linalg.norm(b - a)
    normal = np.array([-along[1], along[0]])

    def side(p):
        return float(along[0] * (p - a)[1] - along[1] * (p - a)[0])

    for sign in (1.0, -1.0):
        pole = ((a + b) / 2 + sign * 30.0 * normal).tolist()
        best, (pa, pm, pb) = posed(pole)
        assert side(pm) * sign > 1.0, (middle, side(pm), sign)
        # The limb swivels about its root-to-end line: the end keeps its mark.
        assert best.converged and best.error_px <= plain.error_px + 1.0
        assert np.linalg.norm(pb - b) < 1.0 and np.linalg.norm(pa - a) < 1e-6


def test_marks_in_the_margin_outside_the_image_are_posed_to(actor):
    """A half-body picture's hips below its frame, a hand beyond its edge: up to half the
    image's width and height outside it, marks are posed to as any. Under weak perspective
    every mark moved by one shift is the same figure moved in the picture plane: the same
    fit, every joint drawn the shift away."""
    shift = np.array([100.0, 200.0])  # the hips (y 326) below the 475 px frame, the hand right of 216 px

    def moved(marks):
        return [{**m, "xy": (np.add(m["xy"], shift)).tolist()} for m in marks]

    hand = {"joint": "LeftHand", "xy": [198, 54], "via": [{"joint": "LeftForeArm", "xy": [185, 147]}]}
    base = sp.pose(actor, _req(targets=[hand]))
    far = sp.pose(
        actor,
        _req(
            orient=moved(_req()["orient"]),
            targets=[{**hand, "xy": moved([hand])[0]["xy"], "via": moved(hand["via"])}],
        ),
    )
    assert far.orientation.residual_px == pytest.approx(base.orientation.residual_px, abs=1e-6)
    assert far.limbs[0].solutions[0].error_px == pytest.approx(base.limbs[0].solutions[0].error_px, abs=1e-6)
    positions = base.solutions[0].positions
    np.testing.assert_allclose(
        far.orientation.project(far.solutions[0].positions),
        base.orientation.project(positions) + shift,
        atol=1e-6,
    )
