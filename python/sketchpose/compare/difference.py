"""Per joint: how far two poses' rotations and bones are apart, in degrees."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from .pose import ComparedPose

_LISTED = 8  # names listed in a message before "and N more"


@dataclass(frozen=True, slots=True)
class JointDifference:
    """``angle_deg``: the angle of the rotation between the joint's two local rotations
    (the root's: its world rotations); ``world_angle_deg``: the same between its world
    rotations, which adds what its parents turned; ``bone_deg``: the angle between the
    world directions of the bone it turns, from it to its child (to its children's mean
    where it has several; ``None`` for a leaf, or a bone of no length)."""

    joint: str
    angle_deg: float
    world_angle_deg: float
    bone_deg: float | None


def rotation_angle_deg(q1: npt.ArrayLike, q2: npt.ArrayLike) -> float:
    """The angle (degrees, 0 to 180) of the rotation taking ``q1`` to ``q2`` (``[x, y, z, w]``):
    ``2 acos(|<q1, q2>|)``, the same for ``q`` and ``-q``. Computed as ``2 atan2(|v|, |w|)``
    of ``q1* q2``, which keeps its precision near 0, where ``acos`` loses it.

    >>> round(rotation_angle_deg([0, 0, 0, 1], [0, 0, math.sin(0.5), math.cos(0.5)]), 6)
    57.29578
    """
    a = np.asarray(q1, dtype=np.float64)
    b = np.asarray(q2, dtype=np.float64)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    w = float(np.dot(a, b))  # the real part of conj(a) * b
    v = a[3] * b[:3] - b[3] * a[:3] - np.cross(a[:3], b[:3])  # its vector part
    return math.degrees(2 * math.atan2(float(np.linalg.norm(v)), abs(w)))


def _direction_deg(u: npt.NDArray[np.float64], v: npt.NDArray[np.float64]) -> float | None:
    if np.linalg.norm(u) < 1e-12 or np.linalg.norm(v) < 1e-12:
        return None
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(u, v))), float(np.dot(u, v))))


def _bones(pose: ComparedPose) -> list[npt.NDArray[np.float64] | None]:
    """Per joint: the vector from it to its children's mean position, ``None`` for a leaf."""
    children: list[list[int]] = [[] for _ in pose.names]
    for i, p in enumerate(pose.parents):
        if p is not None:
            children[p].append(i)
    return [pose.positions[c].mean(axis=0) - pose.positions[i] if c else None for i, c in enumerate(children)]


def _listed(names: Sequence[str]) -> str:
    more = len(names) - _LISTED
    return ", ".join(names[:_LISTED]) + (f" and {more} more" if more > 0 else "")


def check_same_joints(pose: ComparedPose, reference: ComparedPose) -> None:
    """``InputError`` naming ``reference``'s source when the two are not of one rig,
    listing the joints it lacks and those it has in excess."""
    missing = [n for n in pose.names if n not in set(reference.names)]
    extra = [n for n in reference.names if n not in set(pose.names)]
    if not (missing or extra):
        return
    parts = [f"lacks {_listed(missing)}"] if missing else []
    parts += [f"has {_listed(extra)}, which {pose.source} lacks"] if extra else []
    raise InputError(
        reference.source, f"a pose of another rig than {pose.source}'s: it {'; it '.join(parts)}"
    )


def differences(pose: ComparedPose, reference: ComparedPose) -> list[JointDifference]:
    """Each of ``pose``'s joints against ``reference``, the largest ``angle_deg`` first
    (then by name). ``InputError`` when their joints differ (see :func:`check_same_joints`)."""
    check_same_joints(pose, reference)
    at = {n: i for i, n in enumerate(reference.names)}
    world_a, world_b = pose.world_rotations(), reference.world_rotations()
    bones_a, bones_b = _bones(pose), _bones(reference)
    out = []
    for i, name in enumerate(pose.names):
        j = at[name]
        u, v = bones_a[i], bones_b[j]
        bone = None if u is None or v is None else _direction_deg(u, v)
        out.append(
            JointDifference(
                name,
                rotation_angle_deg(pose.local_rotations[i], reference.local_rotations[j]),
                rotation_angle_deg(world_a[i], world_b[j]),
                bone,
            )
        )
    return sorted(out, key=lambda d: (-d.angle_deg, d.joint))
