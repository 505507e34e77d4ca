"""A page's saved session (``"format": "sketchpose-session"``) posed again: its marks made
into the request the page sends (``web/src/session.ts``, ``buildRequest``), posed on the
actor it names, in its view, with its limb choices (``web/src/compose.ts``)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .pose import ComparedPose
from .pose_file import version_problem

if TYPE_CHECKING:
    from ..actor import Actor

SESSION_FORMAT = "sketchpose-session"
SESSION_VERSION = 1

# The default actor's markable joints by what a mark there does (web/src/bones.ts).
_ORIENT = ("Hips", "Spine1", "Neck", "RightArm", "LeftArm", "RightUpLeg", "LeftUpLeg")
_TARGETS = ("Head", "RightHand", "LeftHand", "RightFoot", "LeftFoot")
_VIA = ("RightForeArm", "LeftForeArm", "RightLeg", "LeftLeg")
_SOLUTIONS = 8  # as many as the page asks for (web/src/config.ts)
_FULL_FRAME_DIAGONAL_MM = math.hypot(36.0, 24.0)
"""What a 35 mm-equivalent focal length refers to (web/src/session.ts, ``focalPx``)."""
_FOCAL_MM = (8.0, 800.0)  # the page's FOCAL_MM_RANGE


def _camera(source: str, choices: Mapping[str, Any], size: list[Any]) -> dict[str, Any]:
    """The request's camera for the page's choice: a drawing's weak perspective (sessions
    saved before the choice existed were drawings), or a photo's pinhole of the 35 mm-
    equivalent ``focal_mm``, across the picture's diagonal."""
    c = choices.get("camera")
    if c is None:
        return {"model": "weak-perspective"}
    mm = c.get("focal_mm") if isinstance(c, dict) else None
    model = c.get("model") if isinstance(c, dict) else None
    ok = isinstance(mm, (int, float)) and _FOCAL_MM[0] <= mm <= _FOCAL_MM[1]
    if model not in ("weak-perspective", "perspective") or not ok:
        raise InputError(
            f"{source}: session.choices.camera",
            'must be {model: "weak-perspective" | "perspective", focal_mm: 8 to 800}',
        )
    if model == "weak-perspective":
        return {"model": model}
    return {"model": model, "focal_px": mm * math.hypot(*size) / _FULL_FRAME_DIAGONAL_MM}


def _marks_as(actor: Actor) -> dict[str, str]:
    """The actor's joint for each default-actor joint a mark is made on: by role, the
    joint nearest the root where several share one, as the server maps them for the page."""
    from ..actors import DEFAULT_ROLES

    if actor.name == "default":
        return {n: n for n in actor.names}
    by_role: dict[str, str] = {}
    for name in actor.names:  # parents first
        role = actor.roles.get(name)
        if role is not None:
            by_role.setdefault(role, name)
    return {n: by_role[r] for n, r in DEFAULT_ROLES.items() if r in by_role}


def _marks(source: str, data: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    marks = data.get("marks")
    if not isinstance(marks, list):
        raise InputError(f"{source}: session.marks", "must be a list")
    out = {}
    for i, m in enumerate(marks):
        joint = m.get("joint") if isinstance(m, dict) else None
        if joint not in (*_ORIENT, *_TARGETS, *_VIA):
            raise InputError(f"{source}: session.marks[{i}].joint", f"unknown joint {str(joint)[:40]}")
        xy = m.get("xy")
        ok = isinstance(xy, list) and len(xy) == 2
        if not (ok and all(isinstance(v, (int, float)) and math.isfinite(v) for v in xy)):
            raise InputError(f"{source}: session.marks[{i}].xy", "must be [x, y]")
        out[joint] = (float(xy[0]), float(xy[1]))
    return out


def _actor(source: str, data: Mapping[str, Any], rig: Actor | None, rig_sha256: str | None) -> Actor:
    from ..actor import Actor

    named = data.get("rig")
    if named is None:
        return Actor.default()
    sha = named.get("sha256") if isinstance(named, dict) else None
    if not isinstance(sha, str):
        raise InputError(f"{source}: session.rig", "must be null or {name, sha256}")
    if rig is None or rig_sha256 != sha:
        name = str(named.get("name", "a rig"))[:60]
        raise InputError(
            f"{source}: session.rig",
            f"posed on the rig {name!r} (SHA-256 {sha[:12]}...), which is not the actor given (--actor)",
        )
    return rig


def pose_of_session(
    source: str, data: Mapping[str, Any], rig: Actor | None = None, rig_sha256: str | None = None
) -> ComparedPose:
    """The pose the page showed for the session ``data`` (a parsed session file called
    ``source``). A session posed on a rig needs that rig as ``rig``, with its file's SHA-256."""
    from ..api import pose

    version = data.get("version")
    if version != SESSION_VERSION:
        raise InputError(f"{source}: session.version", version_problem(version, SESSION_VERSION))
    picture = data.get("picture")
    size = [picture.get(k) if isinstance(picture, dict) else None for k in ("width", "height")]
    if not all(isinstance(v, (int, float)) and v > 0 for v in size):
        raise InputError(f"{source}: session.picture", "must have a width and height")
    marks = _marks(source, data)
    actor = _actor(source, data, rig, rig_sha256)
    mapped = _marks_as(actor)
    at = {mapped[j]: xy for j, xy in marks.items() if j in mapped}
    choices = data.get("choices") if isinstance(data.get("choices"), dict) else {}
    request = {
        "version": 1,
        "actor": "default",
        "image": {"width": size[0], "height": size[1]},
        "camera": _camera(source, choices, size),
        "orient": [{"joint": mapped[j], "xy": marks[j]} for j in _ORIENT if j in marks and j in mapped],
        "targets": [
            {
                "joint": mapped[j],
                "xy": marks[j],
                "via": [{"joint": v, "xy": at[v]} for v in actor.chain(mapped[j])[1:] if v in at],
            }
            for j in _TARGETS
            if j in marks and j in mapped
        ],
        "solutions": _SOLUTIONS,
        # Sessions saved before the choice existed were posed with the actor's proportions.
        "proportions": "drawing" if choices.get("proportions", "actor") == "drawing" else "actor",
    }
    try:
        result = pose(actor, request, view=1 if choices.get("view") == 1 else 0)
    except InputError as e:
        raise InputError(f"{source}: {e.field}", e.problem) from None
    wanted = choices.get("limbs") if isinstance(choices.get("limbs"), dict) else {}
    best = result.solutions[0]
    local = np.array(best.local_rotations, dtype=np.float64)
    local[0] = best.world_rotations[0]  # the root's in the world, as a pose file has it
    index = {n: i for i, n in enumerate(actor.names)}
    for limb in result.limbs:
        rank = wanted.get(limb.target)
        rank = rank if isinstance(rank, int) and 1 <= rank <= len(limb.solutions) else 1
        for joint, q in zip(limb.chain[:-1], limb.solutions[rank - 1].local_rotations, strict=True):
            local[index[joint]] = q
    shaped = actor.with_bone_scales(result.bone_scales) if result.bone_scales else actor
    shift = best.positions[0] - np.asarray(shaped.joints[0]["offset"], dtype=np.float64)
    return ComparedPose.of_actor(source, shaped, local, shift)
