"""Foot contact: where a foot's mark stays put, the foot stays planted.

1. **Intervals.** A foot's mark (the ankle's, a target or a via mark) is still between
   two frames when it moves less than ``speed`` times the figure's size in pixels (the
   median over frames of the marks' larger extent); at least ``frames`` frames joined by
   still steps are a contact interval.
2. **Where.** Over an interval the ankle is held at its mean 3D position over the
   interval's frames; for ``blend`` frames on either side it is drawn towards that place
   by a weight that falls linearly to 0, so the foot eases in and out without a pop.
3. **How.** Each frame's leg is re-posed by a two-bone IK in 3D: the knee bends about the
   leg's bend axis until hip to ankle is as long as hip to the goal, the hip then turns
   the ankle onto the goal (``_native.rotation_between``) and swivels about the hip-goal
   line to keep the knee as near as it was (its mark), the foot keeps its world rotation.
   The hip, the knee and the ankle are then put inside their limits
   (``_native.project_limits``); where the limits moved the ankle off the goal, a least
   squares turn of the hip and the knee within their limits finishes it. The pelvis and
   every joint outside the leg are left as they were.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from .. import _native
from ..actor import Actor
from ..actors.prior import role_joints
from ..errors import InputError

__all__ = ["Contact", "FootContact", "Leg", "contact_intervals", "legs_of", "plant_feet"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FootContact:
    """The foot-contact step's thresholds (``sketchpose video --foot-contact``)."""

    speed: float = 0.008
    """a foot's mark is still below this many figure sizes per frame"""
    frames: int = 5
    """the fewest consecutive still frames that make a contact"""
    blend: int = 3
    """frames over which a planted foot eases in and out"""
    root_depth: bool = True
    """weak perspective: the root's depth (which no mark shows) follows the planted feet
    before the legs are re-posed, so that a foot on the ground carries the body in depth"""

    def check(self) -> None:
        if not (self.speed > 0 and np.isfinite(self.speed)):
            raise InputError("foot_speed", f"must be a positive number, got {self.speed:g}")
        if self.frames < 2:
            raise InputError("foot_frames", f"must be >= 2, got {self.frames}")
        if self.blend < 0:
            raise InputError("foot_blend", f"must be >= 0, got {self.blend}")


@dataclass(frozen=True)
class Leg:
    side: str
    hip: int
    knee: int
    ankle: int
    mark: int
    """the column of the ankle's mark in the sequence's marks"""


@dataclass(frozen=True)
class Contact:
    """A planted interval of one foot: frames ``start`` to ``end`` inclusive, the ankle
    held at ``position``; ``miss_m`` the farthest the IK left it from there."""

    side: str
    start: int
    end: int
    position: tuple[float, float, float]
    miss_m: float


def legs_of(actor: Actor, mark_joints: Sequence[str]) -> list[Leg]:
    """The actor's legs (by role) whose ankle has a mark; ``mark_joints`` names each mark
    column's joint."""
    joint_of = role_joints(actor.names, actor.roles)
    out = []
    for side in "lr":
        roles = [f"{side}_{p}" for p in ("hip", "knee", "ankle")]
        if not all(r in joint_of for r in roles):
            continue
        hip, knee, ankle = (joint_of[r] for r in roles)
        name = actor.names[ankle]
        if name in mark_joints:
            out.append(Leg(side, hip, knee, ankle, list(mark_joints).index(name)))
    return out


def figure_size_px(marks: FloatArray) -> float:
    """The median over frames of the marks' larger extent ``(frames, marks, 2)``, NaN-safe."""
    extent = np.nanmax(marks, axis=1) - np.nanmin(marks, axis=1)
    return float(np.nanmedian(np.nanmax(extent, axis=1)))


def contact_intervals(track: FloatArray, threshold_px: float, frames: int) -> list[tuple[int, int]]:
    """Runs (first, last frame) of at least ``frames`` frames in which the mark
    ``track`` ``(frames, 2)`` moves less than ``threshold_px`` from each frame to the
    next (a frame without the mark breaks a run)."""
    step = np.linalg.norm(np.diff(track, axis=0), axis=-1)
    still = np.where(np.isnan(step), False, step < threshold_px)
    out = []
    t = 0
    while t < len(still):
        if not still[t]:
            t += 1
            continue
        u = t
        while u + 1 < len(still) and still[u + 1]:
            u += 1
        if u - t + 2 >= frames:  # steps t..u join frames t..u + 1
            out.append((t, u + 1))
        t = u + 1
    return out


def _turned(local: FloatArray, parent_world: FloatArray, joint: int, turn: Rotation) -> None:
    """Turns ``joint`` by ``turn`` in the world (its parent's world rotation given)."""
    parent = Rotation.from_quat(parent_world)
    local[joint] = (parent.inv() * turn * parent * Rotation.from_quat(local[joint])).as_quat()


def _bend_axis(actor: Actor, world: FloatArray, leg: Leg, thigh: FloatArray, shin: FloatArray) -> FloatArray:
    """The axis the knee bends about: normal to thigh and shin, or, for a straight leg,
    the knee's hinge axis (or any normal to the thigh)."""
    n = np.cross(thigh, shin)
    if np.linalg.norm(n) > 1e-9 * np.linalg.norm(thigh) * np.linalg.norm(shin):
        return np.asarray(n / np.linalg.norm(n))
    limit = actor.joints[leg.knee]["limit"]
    axis = np.asarray(limit.get("axis", [1.0, 0.0, 0.0]), dtype=np.float64)
    axis = Rotation.from_quat(world[leg.knee]).apply(axis)
    axis -= thigh * (axis @ thigh) / (thigh @ thigh)
    return np.asarray(axis / np.linalg.norm(axis))


def _two_bone(actor: Actor, local: FloatArray, root: FloatArray, leg: Leg, goal: FloatArray) -> FloatArray:
    """``local`` with the leg's hip, knee and ankle posed in closed form so that the ankle
    is at ``goal`` (as near as the leg's lengths allow), the knee kept near its place and
    the foot's world rotation kept; before the limits."""
    out = local.copy()
    pos, world = actor.forward(out, None, root)
    hip, knee, ankle = pos[leg.hip], pos[leg.knee], pos[leg.ankle]
    a, b = np.linalg.norm(knee - hip), np.linalg.norm(ankle - knee)
    c = np.linalg.norm(ankle - hip)
    d = np.clip(np.linalg.norm(goal - hip), abs(a - b) + 1e-9, a + b - 1e-9)
    inner = lambda s: np.arccos(np.clip((a * a + b * b - s * s) / (2 * a * b), -1.0, 1.0))  # noqa: E731
    axis = _bend_axis(actor, world, leg, knee - hip, ankle - knee)
    parents = actor.parents
    _turned(out, world[parents[leg.knee]], leg.knee, Rotation.from_rotvec(axis * (inner(c) - inner(d))))
    pos, world = actor.forward(out, None, root)
    aim = Rotation.from_quat(_native.rotation_between(pos[leg.ankle] - hip, goal - hip))
    u = (goal - hip) / np.linalg.norm(goal - hip)
    flat = lambda v: v - u * (v @ u)  # noqa: E731
    k1, k0 = flat(aim.apply(pos[leg.knee] - hip)), flat(knee - hip)
    swivel = np.arctan2(np.cross(k1, k0) @ u, k1 @ k0)
    _turned(out, world[parents[leg.hip]], leg.hip, Rotation.from_rotvec(u * swivel) * aim)
    foot = world[leg.ankle]  # before the leg moved: its world rotation is kept
    _, moved = actor.forward(out, None, root)
    out[leg.ankle] = (
        Rotation.from_quat(moved[parents[leg.ankle]]).inv() * Rotation.from_quat(foot)
    ).as_quat()
    return out


def _limited(actor: Actor, local: FloatArray, joints: Sequence[int]) -> FloatArray:
    """``local`` with ``joints`` put inside their limits, every other joint as it was."""
    out = local.copy()
    out[list(joints)] = _native.project_limits(actor.skeleton, local)[list(joints)]
    return out


def _reach(actor: Actor, local: FloatArray, root: FloatArray, leg: Leg, goal: FloatArray) -> FloatArray:
    """The leg posed onto ``goal`` inside its limits (two-bone, then least squares where
    the limits moved the ankle)."""
    joints = (leg.hip, leg.knee, leg.ankle)
    out = _limited(actor, _two_bone(actor, local, root, leg, goal), joints)
    if np.linalg.norm(actor.forward(out, None, root)[0][leg.ankle] - goal) < 1e-9:
        return out
    start, turned = out, [leg.hip, leg.knee]

    def posed(x: FloatArray) -> FloatArray:
        p = start.copy()
        p[turned] = (Rotation.from_rotvec(x.reshape(-1, 3)) * Rotation.from_quat(start[turned])).as_quat()
        return _limited(actor, p, joints)

    def miss(x: FloatArray) -> FloatArray:
        return np.asarray(actor.forward(posed(x), None, root)[0][leg.ankle] - goal)

    fit = least_squares(miss, np.zeros(6), xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    better = posed(fit.x)
    return better if np.linalg.norm(miss(fit.x)) < np.linalg.norm(miss(np.zeros(6))) else out


def _weights(n: int, intervals: list[tuple[int, int]], blend: int) -> FloatArray:
    """``(intervals, n)``: 1 inside each interval, falling linearly to 0 over ``blend``
    frames on either side."""
    out = np.zeros((len(intervals), n))
    for i, (s, e) in enumerate(intervals):
        out[i, s : e + 1] = 1.0
        for k in range(1, blend + 1):
            for t in (s - k, e + k):
                if 0 <= t < n:
                    out[i, t] = max(out[i, t], 1.0 - k / (blend + 1))
    return out


def _carried(ankles: list[FloatArray], stance: list[FloatArray]) -> FloatArray:
    """``(n,)``: the root's depth shift under which each leg's ankle ``(n, 3)`` keeps its
    depth while it stands (``stance`` ``(n,)`` weights): between frames the root moves by
    the standing ankles' (weighted) depth change, backwards; with no foot down, not at all.
    Zero on average."""
    n = len(ankles[0])
    step = np.zeros(max(n - 1, 0))
    held = np.zeros_like(step)
    for ankle, w in zip(ankles, stance, strict=True):
        on = np.minimum(w[:-1], w[1:])
        step -= on * np.diff(ankle[:, 2])
        held += on
    shift = np.concatenate([[0.0], np.cumsum(step / np.maximum(held, 1.0))])
    return np.asarray(shift - shift.mean())


def plant_feet(
    actor: Actor,
    local: FloatArray,
    roots: FloatArray,
    marks: FloatArray,
    legs: Sequence[Leg],
    options: FootContact,
    weak: bool,
) -> tuple[FloatArray, FloatArray, list[Contact]]:
    """The poses ``local`` ``(frames, joints, 4)`` and root placements ``roots`` with each
    leg's foot planted over its contact intervals found in ``marks`` ``(frames, marks,
    2)`` (see the module's doc; ``weak``: under weak perspective, where the root's depth
    may follow the feet), and those intervals."""
    out = np.array(local, dtype=np.float64)
    roots = np.array(roots, dtype=np.float64)
    n = len(out)
    threshold = options.speed * figure_size_px(marks)
    found = [(leg, contact_intervals(marks[:, leg.mark], threshold, options.frames)) for leg in legs]
    found = [(leg, intervals) for leg, intervals in found if intervals]
    if weak and options.root_depth and found:
        ankles = [
            np.array([actor.forward(out[t], None, roots[t])[0][leg.ankle] for t in range(n)])
            for leg, _ in found
        ]
        stance = [_weights(n, intervals, options.blend).max(axis=0) for _, intervals in found]
        roots[:, 2] += _carried(ankles, stance)
    contacts: list[Contact] = []
    for leg, intervals in found:
        ankle = np.array([actor.forward(out[t], None, roots[t])[0][leg.ankle] for t in range(n)])
        places = [ankle[s : e + 1].mean(axis=0) for s, e in intervals]
        each = _weights(n, intervals, options.blend)
        weight = each.sum(axis=0)
        pull = each.T @ np.array(places)  # the weighted sum of the goals that pull on each frame
        inside = np.zeros(n, dtype=bool)
        for s, e in intervals:
            inside[s : e + 1] = True
        misses = np.zeros(n)
        for t in np.flatnonzero(weight > 0):
            # overlapping ramps share the pull; inside an interval its own place wins
            if inside[t]:
                goal = next(p for (s, e), p in zip(intervals, places, strict=True) if s <= t <= e)
            else:
                total = max(weight[t], 1.0)
                goal = ankle[t] + (pull[t] - weight[t] * ankle[t]) / total
            out[t] = _reach(actor, out[t], roots[t], leg, goal)
            misses[t] = np.linalg.norm(actor.forward(out[t], None, roots[t])[0][leg.ankle] - goal)
        for (s, e), p in zip(intervals, places, strict=True):
            contacts.append(
                Contact(leg.side, s, e, tuple(float(v) for v in p), float(misses[s : e + 1].max()))
            )
    return out, roots, contacts
