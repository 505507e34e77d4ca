"""An actor from any humanoid rig: units, axes, roles, limits and segment masses.

- **Roles.** By name or by shape (:mod:`.roles`); a rig without ``REQUIRED_ROLES`` is
  refused, naming the roles it lacks and ``--roles``, rather than made an actor of fixed
  joints of no mass.
- **Units.** The stature (the rest pose's height, End Sites included) picks the unit
  whose metres come nearest the stature the legs' share of it suggests
  (:func:`expected_stature_m`: 1.7 m for an adult, 1.2 m for a child's proportions):
  metres, centimetres, millimetres, inches or CMU units (0.0564 m, the ASF convention
  ``(1 / 0.45) inch``); ``unit=`` overrides it.
- **Axes.** The actor's model frame is the project's (+Y up, facing +Z, left +X). The
  rig's up (feet to head) and left (right to left hip and shoulder) are snapped to the
  nearest file axes; that signed permutation, ``model_from_file``, becomes the root's
  rest rotation, so the joints keep the file's own local frames.
- **Joints kept.** Those with a role or a role below them; fingers, twist bones, toes'
  ends and face bones (nothing with a role below) stay in the file and are written back
  as they were, but are not posed.
- **Limits and masses by role** from the default actor (``actors/default_actor.json``):
  a cone or hinge is moved into the joint's rest frame. Torso joints, shoulders and hips
  keep the default's directions relative to the body (``model_from_file`` aligns them);
  the other limb joints take them relative to their own rest bone, so an A-pose or
  bent-elbow rest pose is admitted as rest. A role that several joints share
  (``spine``, ``neck``, clavicles) gives each of the ``k`` joints ``1/k`` of the range;
  its segment mass goes to the lowest of them. Masses are the default's (73 kg unless
  ``mass_kg``), centres of mass scaled by the stature ratio.
- **Joints with no role** (``LHipJoint``, ``CC_Base_Pelvis``, a twist bone inside a
  limb): no mass, a ``fixed`` limit. The torso is every strict ancestor of the
  shoulders, hips and head, as in the default actor.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _native
from ..actors.default import DEFAULT_MASS_KG, DEFAULT_ROLES, DEFAULT_STATURE_M, default_joints
from ..errors import InputError, RigError
from .bvh import MAX_OFFSET
from .rig import FloatArray, Rig
from .roles import REQUIRED_ROLES, SHARED_ROLES, assign_roles

__all__ = ["UNITS", "RigBinding", "detect_unit", "expected_stature_m", "file_axes", "rig_actor_joints"]

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.0254 / 0.45}
"""Metres per file unit."""
_TYPICAL_STATURE_M = 1.7
_ADULT_LEG_SHARE = 0.56
_CHILD_LEGS = (0.53, 1.2)  # a child's leg share at most, and the stature read then (m)

_DEFAULT_BY_ROLE = {role: name for name, role in DEFAULT_ROLES.items()}
_BODY_FIXED = {"pelvis", "spine", "chest", "neck", "head", "l_clavicle", "r_clavicle"}
_BODY_IF_FEASIBLE = {"l_shoulder", "r_shoulder", "l_hip", "r_hip"}


@dataclass(frozen=True)
class RigBinding:
    """How an actor sits on its rig: actor joint ``i`` is rig joint ``joints[i]``;
    ``model_from_file`` ``[x, y, z, w]`` and ``unit_m`` (metres per file unit) convert
    the file's frame and units into the actor's."""

    rig: Rig
    joints: list[int]
    roles: dict[str, str]
    unit: str
    unit_m: float
    model_from_file: FloatArray
    stature_m: float


def expected_stature_m(leg_share: float | None) -> float:
    """The stature to read a rig's unit by, from its legs' share of its stature (hip to
    knee to ankle, over the rest pose's height, End Sites included): a child's legs are
    shorter for its height. Measured so on this project's rigs (``shared/data/bvh``),
    adults' shares are 0.56 to 0.62 and the children's drawings' (Animated Drawings)
    0.48 to 0.53; 1.7 m from 0.56 up, 1.2 m up to 0.53, linear between, 1.7 m without legs.
    1.2 m still reads any adult of 1.5 to 1.9 m in the right unit (the units are at least
    2.2 times apart, the nearest wrong reading of 1.7 m is 0.76 or 3.8 m), and reads a
    child of 0.9 to 1.3 m right where 1.7 m took inches for CMU units.

    >>> expected_stature_m(0.6), expected_stature_m(0.5), round(expected_stature_m(0.545), 2)
    (1.7, 1.2, 1.45)
    """
    if leg_share is None or not math.isfinite(leg_share):
        return _TYPICAL_STATURE_M
    (lo, lo_m), (hi, hi_m) = _CHILD_LEGS, (_ADULT_LEG_SHARE, _TYPICAL_STATURE_M)
    t = min(max((leg_share - lo) / (hi - lo), 0.0), 1.0)
    return lo_m + t * (hi_m - lo_m)


def detect_unit(stature_in_file_units: float, leg_share: float | None = None) -> str:
    """The unit whose metres bring the stature nearest the one the proportions suggest
    (:func:`expected_stature_m`; a typical adult's without them)."""
    if not math.isfinite(stature_in_file_units) or stature_in_file_units <= 0:
        raise RigError(f"the rig's rest pose has no height ({stature_in_file_units:g}); cannot tell its unit")
    expected = expected_stature_m(leg_share)
    return min(UNITS, key=lambda u: abs(math.log(stature_in_file_units * UNITS[u] / expected)))


def _leg_share(roles: Mapping[int, str], model: FloatArray) -> float | None:
    """The legs' length (hip to knee to ankle, the mean of the two) over the stature."""
    by_role = {r: j for j, r in roles.items()}
    stature = float(np.ptp(model[:, 1]))
    legs = [
        float(np.linalg.norm(model[by_role[f"{s}_knee"]] - model[by_role[f"{s}_hip"]]))
        + float(np.linalg.norm(model[by_role[f"{s}_ankle"]] - model[by_role[f"{s}_knee"]]))
        for s in "lr"
        if {f"{s}_hip", f"{s}_knee", f"{s}_ankle"} <= by_role.keys()
    ]
    return float(np.mean(legs)) / stature if legs and stature > 0 else None


def file_axes(rest: FloatArray, roles: Mapping[int, str]) -> Rotation | None:
    """``model_from_file``: the signed axis permutation taking the rig's up to +Y and its
    left to +X, from its rest positions (file axes) and the roles found; None when the
    roles do not say (no pair of sides, no top or no feet, or up along left)."""
    by_role: dict[str, int] = {}
    for j, r in roles.items():
        by_role.setdefault(r, j)
    pairs = [("l_hip", "r_hip"), ("l_shoulder", "r_shoulder")]
    lefts = [rest[by_role[a]] - rest[by_role[b]] for a, b in pairs if a in by_role and b in by_role]
    top = next((by_role[r] for r in ("head", "neck", "chest") if r in by_role), None)
    feet = [by_role[r] for r in ("l_ankle", "r_ankle", "l_hip", "r_hip", "pelvis") if r in by_role]
    if not lefts or top is None or not feet:
        return None
    left = np.sum(lefts, axis=0)
    up = rest[top] - np.mean(rest[feet], axis=0)

    def snap(v: FloatArray) -> FloatArray:
        axis = np.zeros(3)
        k = int(np.argmax(np.abs(v)))
        axis[k] = math.copysign(1.0, v[k])
        return axis

    x, y = snap(left), snap(up)
    if abs(x @ y) > 0.5:
        return None
    return Rotation.from_matrix(np.vstack([x, y, np.cross(x, y)]))


def _mapped_limit(limit: Mapping, frame: Rotation, share: int) -> dict:
    kind = limit["type"]
    if kind in ("free", "fixed"):
        return {"type": kind}
    if kind == "hinge":
        lo, hi = limit["range"]
        return {
            "type": "hinge",
            "axis": frame.apply(limit["axis"]).tolist(),
            "range": [lo / share, hi / share],
        }
    lo, hi = limit["twist"]
    return {
        "type": "ball",
        "axis": frame.apply(limit["axis"]).tolist(),
        "ref": frame.apply(limit["ref"]).tolist(),
        "swing": [a / share for a in limit["swing"]],
        "twist": [lo / share, hi / share],
    }


def _check_offsets(rig: Rig) -> None:
    """Every offset and tip within ``MAX_OFFSET`` file units (at most as many metres in
    any of ``UNITS``): SciPy would otherwise meet the overflow as a zero quaternion."""
    for j, name in enumerate(rig.names):
        for what, v in (("offset", rig.offsets[j]), ("tip", rig.tips[j])):
            if v is not None and not np.abs(v).max() <= MAX_OFFSET:
                raise RigError(
                    f"{rig.path or rig.name}: joint '{name}': its {what} {np.abs(v).max():g} is beyond"
                    f" the largest supported, {MAX_OFFSET:g} file units"
                )


def rig_actor_joints(
    rig: Rig,
    *,
    unit: str | None = None,
    mapping: Mapping[str, str] | None = None,
    mass_kg: float = DEFAULT_MASS_KG,
) -> tuple[list[dict], RigBinding]:
    """The actor's joint dicts (as ``Actor(joints)`` takes them) and its binding to ``rig``."""
    if unit is not None and unit not in UNITS:
        raise RigError(f"unknown unit '{unit}'; expected one of {', '.join(UNITS)}", "unit")
    _check_offsets(rig)
    rest_file = rig.rest_positions()
    roles = assign_roles(rig.names, rig.parents, mapping, rest_file[: len(rig)])  # without the tips
    missing = [r for r in REQUIRED_ROLES if r not in roles.values()]
    if missing:
        found = f"{len(set(roles.values()))} roles found" if roles else "no roles found"
        raise RigError(
            f"{rig.path or rig.name}: no joint for the roles {', '.join(missing)} ({found}, by name or "
            "by the skeleton's shape); name them with --roles MAPPING.json, a JSON object of "
            "joint name -> role",
            "roles",
        )
    axes = file_axes(rest_file, roles)
    C = Rotation.identity() if axes is None else axes
    model = C.apply(rest_file)
    heights = model[:, 1]
    stature_units = float(heights.max() - heights.min())
    unit = unit or rig.extra.get("default_unit") or detect_unit(stature_units, _leg_share(roles, model))
    unit_m = UNITS[unit]
    stature_m = stature_units * unit_m

    n = len(rig)
    has_role_below = [False] * n
    for j in reversed(range(n)):
        if j in roles:
            has_role_below[j] = True
        p = rig.parents[j]
        if p is not None and has_role_below[j]:
            has_role_below[p] = True
    keep = [j for j in range(n) if has_role_below[j]] if roles else list(range(n))
    new_index = {j: i for i, j in enumerate(keep)}

    torso_of = {"l_shoulder", "r_shoulder", "l_hip", "r_hip", "head"}
    torso: set[int] = set()
    for j, r in roles.items():
        if r in torso_of:
            p = rig.parents[j]
            while p is not None:
                torso.add(p)
                p = rig.parents[p]

    joints = []
    for j in keep:
        p = rig.parents[j]
        offset = np.asarray(rig.offsets[j], dtype=np.float64) * unit_m
        rest = Rotation.from_quat(rig.rest_rotations[j])
        if p is None:
            offset, rest = C.apply(offset), C * rest
        joints.append(
            {
                "name": rig.names[j],
                "parent": None if p is None else new_index[p],
                "offset": offset.tolist(),
                "rest_rotation": rest.as_quat().tolist(),
                "mass_kg": 0.0,
                "com_local": [0.0, 0.0, 0.0],
                "limit": {"type": "fixed"},
                "torso": j in torso,
            }
        )
    try:
        draft = _native.Skeleton(joints)
    except InputError as e:
        raise RigError(f"{rig.name}: {e.problem}") from None
    _, world_q = draft.forward(np.array([jd["rest_rotation"] for jd in joints]))
    bones = draft.bones()

    defaults = {d["name"]: d for d in default_joints(DEFAULT_STATURE_M, mass_kg)}
    default_bones = dict(zip(defaults, _native.Skeleton(list(defaults.values())).bones(), strict=True))
    share = Counter(roles[j] for j in keep if j in roles)
    massed: set[str] = set()
    for i, j in enumerate(keep):
        role = roles.get(j)
        if role is None:
            continue
        d = defaults[_DEFAULT_BY_ROLE[role]]
        world_from_joint = Rotation.from_quat(world_q[i])
        bone_world = world_from_joint.apply(bones[i])
        # The default joint's frame is the world's (rest rotations are the identity), so
        # the turn from its bone to the rig's is the delta its limit is asked about.
        default_bone = default_bones[d["name"]]
        turn = _native.rotation_between(default_bone, bone_world)
        align = Rotation.identity()
        if role not in _BODY_FIXED and not (
            role in _BODY_IF_FEASIBLE
            and d["limit"]["type"] == "ball"
            and _native.limit_admits(d["limit"], turn, default_bone)
        ):
            align = Rotation.from_quat(turn)
        frame = world_from_joint.inv() * align
        k = share[role] if role in SHARED_ROLES else 1
        joints[i]["limit"] = _mapped_limit(d["limit"], frame, k)
        if role not in massed:
            massed.add(role)
            joints[i]["mass_kg"] = d["mass_kg"]
            joints[i]["com_local"] = frame.apply(
                np.asarray(d["com_local"]) * stature_m / DEFAULT_STATURE_M
            ).tolist()
    binding = RigBinding(
        rig=rig,
        joints=keep,
        roles={rig.names[j]: r for j, r in roles.items()},
        unit=unit,
        unit_m=unit_m,
        model_from_file=C.as_quat(),
        stature_m=stature_m,
    )
    return joints, binding


def frame_placement(
    binding: RigBinding, translations: FloatArray, rotations: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A file pose (per rig joint: translation in the parent frame, file units; local
    rotation ``[x, y, z, w]``) as the actor's ``(local_rotations, root_translation)`` for
    ``Actor.forward`` (the root's rotation stays in its local rotation). Translations of
    joints other than the root are not posable and are left at their offsets."""
    C = Rotation.from_quat(binding.model_from_file)
    root = binding.joints[0]
    local = np.array([rotations[j] for j in binding.joints], dtype=np.float64)
    local[0] = (C * Rotation.from_quat(rotations[root])).as_quat()
    shift = C.apply((np.asarray(translations[root]) - binding.rig.offsets[root]) * binding.unit_m)
    return local, shift
