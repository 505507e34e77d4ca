"""A pose file: ``sketchpose pose --format json``'s ``pose.json`` (``{joint: {"rotation":
[x, y, z, w]}}``) or the page's *Export pose* document (``"format": "sketchpose-pose"``,
each joint's ``local_rotation`` and ``position``)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .pose import ComparedPose

if TYPE_CHECKING:
    from ..actor import Actor

PAGE_POSE_FORMAT = "sketchpose-pose"
PAGE_POSE_VERSION = 1


def version_problem(version: Any, known: int) -> str:
    """Why a file's ``version`` cannot be read: newer than this sketchpose, or not one."""
    if isinstance(version, int) and not isinstance(version, bool) and version > known:
        return f"{version} is newer than this sketchpose reads ({known}); update sketchpose to read it"
    return f"must be {known}, got {str(version)[:40]}"


def _numbers(value: Any, length: int, field: str) -> list[float]:
    ok = (
        isinstance(value, list)
        and len(value) == length
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    )
    if not ok:
        raise InputError(field, f"expected {length} finite numbers, got {str(value)[:60]}")
    return [float(v) for v in value]


def _rotation(value: Any, field: str) -> list[float]:
    q = _numbers(value, 4, field)
    norm = math.sqrt(sum(v * v for v in q))
    if norm < 1e-9:
        raise InputError(field, "a rotation of zero length")
    return [v / norm for v in q]


def _check_joints(source: str, actor: Actor, given: Mapping[str, Any], where: str) -> None:
    missing = [n for n in actor.names if n not in given]
    unknown = [n for n in given if n not in set(actor.names)]
    if missing or unknown:
        what = (
            f"lacks {', '.join(missing[:8])}" if missing else f"has joints it lacks: {', '.join(unknown[:8])}"
        )
        raise InputError(f"{source}: {where}", f"not a pose of the actor {actor.name!r}: it {what}")


def pose_of_file(source: str, data: Mapping[str, Any], actor: Actor) -> ComparedPose:
    """The pose in ``data`` (a parsed pose file called ``source``), of ``actor``'s joints."""
    if data.get("format") == PAGE_POSE_FORMAT:
        if data.get("version") != PAGE_POSE_VERSION:
            raise InputError(f"{source}: version", version_problem(data.get("version"), PAGE_POSE_VERSION))
        joints = data.get("joints")
        if not isinstance(joints, dict):
            raise InputError(f"{source}: joints", "must map each joint to its pose")
        _check_joints(source, actor, joints, "joints")
        local = np.array(
            [
                _rotation((joints[n] or {}).get("local_rotation"), f"{source}: joints.{n}.local_rotation")
                for n in actor.names
            ]
        )
        root = _numbers(
            (joints[actor.names[0]] or {}).get("position"), 3, f"{source}: joints.{actor.names[0]}.position"
        )
        scales = data.get("bone_scales") or {}
        if not isinstance(scales, dict):
            raise InputError(f"{source}: bone_scales", "must map joint names to factors")
        if scales:  # the page posed a drawing's scaled bones: its positions are of those
            factors = {k: _numbers([v], 1, f"{source}: bone_scales.{k}")[0] for k, v in scales.items()}
            actor = actor.with_bone_scales(factors)
        shift = np.asarray(root) - np.asarray(actor.joints[0]["offset"], dtype=np.float64)
        return ComparedPose.of_actor(source, actor, local, shift)
    _check_joints(source, actor, data, "joints")
    local = np.array(
        [
            _rotation(
                data[n].get("rotation") if isinstance(data[n], dict) else None, f"{source}: {n}.rotation"
            )
            for n in actor.names
        ]
    )
    return ComparedPose.of_actor(source, actor, local)
