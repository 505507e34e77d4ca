"""The core's rig numerics through `_native`, against values worked out by hand."""

import math

import numpy as np
import pytest

from sketchpose import _native
from sketchpose.rigs.rig import Rig

S = math.sqrt(0.5)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    u, w = q[:3], q[3]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _about(axis: list[float], angle: float) -> np.ndarray:
    return np.array([*(np.asarray(axis) * math.sin(angle / 2)), math.cos(angle / 2)])


def test_rotation_between_x_and_y_is_a_quarter_turn_about_z() -> None:
    q = _native.rotation_between(np.array([2.0, 0, 0]), np.array([0, 3.0, 0]))
    np.testing.assert_allclose(q, [0, 0, S, S], atol=1e-12)


def test_rotation_between_opposite_directions_is_a_half_turn_onto_the_other() -> None:
    a = np.array([0.0, 0, 1])
    q = _native.rotation_between(a, -a)
    assert abs(q[3]) < 1e-12
    np.testing.assert_allclose(_rotate(q, a), -a, atol=1e-12)


def test_rotation_between_rejects_a_zero_direction() -> None:
    with pytest.raises(ValueError, match="a must be non-zero"):
        _native.rotation_between(np.zeros(3), np.array([1.0, 0, 0]))


BALL = {"type": "ball", "axis": [1, 0, 0], "ref": [0, 1, 0], "swing": [0.5, 0.3], "twist": [-0.1, 0.2]}
BONE = np.array([1.0, 0, 0])


@pytest.mark.parametrize(
    ("delta", "admitted"),
    [
        (_about([0, 0, 1], 0.45), True),  # the bone swings 0.45 rad towards ref (half-angle 0.5)
        (_about([0, 0, 1], 0.55), False),
        (_about([0, 1, 0], 0.25), True),  # a swing towards -z, where the half-angle is 0.3
        (_about([0, 1, 0], 0.35), False),
        (_about([1, 0, 0], 0.15), True),  # a twist about the bone within [-0.1, 0.2]
        (_about([1, 0, 0], -0.15), False),
    ],
)
def test_limit_admits_a_ball_joint_inside_its_cone_and_twist_range(delta: np.ndarray, admitted: bool) -> None:
    assert _native.limit_admits(BALL, delta, BONE) is admitted


def test_limit_admits_hinges_in_range_and_fixed_joints_at_rest_only() -> None:
    hinge = {"type": "hinge", "axis": [0, 0, 1], "range": [0.0, 1.0]}
    assert _native.limit_admits(hinge, _about([0, 0, 1], 0.5), BONE)
    assert not _native.limit_admits(hinge, _about([0, 0, 1], -0.2), BONE)
    assert not _native.limit_admits(hinge, _about([1, 0, 0], 0.5), BONE)
    fixed = {"type": "fixed"}
    assert _native.limit_admits(fixed, np.array([0, 0, 0, 1.0]), BONE)
    assert not _native.limit_admits(fixed, _about([0, 1, 0], 0.1), BONE)


def test_forward_kinematics_of_a_two_joint_chain_by_hand() -> None:
    # Root at (1, 0, 0) turned a quarter turn about z; its child 2 along the root's x (world
    # +y), turned a quarter turn about z again; the grandchild 1 along the child's x (world -x).
    quarter = _about([0, 0, 1], math.pi / 2)
    positions, rotations = _native.forward_kinematics(
        [None, 0, 1],
        np.array([[1.0, 0, 0], [2.0, 0, 0], [1.0, 0, 0]]),
        np.array([quarter, quarter, [0, 0, 0, 1.0]]),
    )
    np.testing.assert_allclose(positions, [[1, 0, 0], [1, 2, 0], [0, 2, 0]], atol=1e-12)
    np.testing.assert_allclose(np.abs(rotations[2]), [0, 0, 1, 0], atol=1e-12)


def test_forward_kinematics_rejects_a_child_before_its_parent() -> None:
    with pytest.raises(ValueError, match="comes before its parent"):
        _native.forward_kinematics([None, 2, 0], np.zeros((3, 3)), np.tile([0, 0, 0, 1.0], (3, 1)))


def test_rig_rest_positions_compose_offsets_rotations_and_tips_with_two_roots() -> None:
    quarter = _about([0, 0, 1], math.pi / 2)
    rig = Rig(
        name="t",
        kind="bvh",
        names=["a", "b", "c"],
        parents=[None, 0, None],
        offsets=np.array([[0.0, 1, 0], [3.0, 0, 0], [5.0, 5, 5]]),
        rest_rotations=np.array([quarter, [0, 0, 0, 1.0], [0, 0, 0, 1.0]]),
        tips=[None, np.array([1.0, 0, 0]), None],
    )
    # b sits 3 along a's x, which the quarter turn points along +y; b's tip 1 further.
    np.testing.assert_allclose(rig.rest_positions(), [[0, 1, 0], [0, 4, 0], [5, 5, 5], [0, 5, 0]], atol=1e-12)
