"""The actor: a posable skeleton, built in or read from a rig file."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import _native
from .actors.default import DEFAULT_MASS_KG, DEFAULT_ROLES, DEFAULT_STATURE_M, default_joints
from .actors.face import FACE_SITES
from .actors.prior import limb_priors, role_joints
from .errors import InputError, InvalidSkeletonError, RigError, UnknownJointError, did_you_mean

if TYPE_CHECKING:
    from .rigs import RigBinding

__all__ = ["Actor"]

FloatArray = npt.NDArray[np.float64]


class Actor:
    """A posable skeleton: joint names, hierarchy, rest pose, segments and limits.

    Units are metres, kilograms and radians; the rest pose stands on y = 0 facing +Z.
    """

    def __init__(
        self,
        joints: Sequence[Mapping[str, Any]],
        name: str = "custom",
        binding: RigBinding | None = None,
        roles: Mapping[str, str] | None = None,
    ) -> None:
        self.name = name
        self.joints: list[dict[str, Any]] = [dict(j) for j in joints]
        # Joint name -> body role (``rigs.roles``): a rig's from its binding; with them the
        # limbs get the learned pose prior.
        self.roles: dict[str, str] = dict(roles if roles is not None else binding.roles if binding else {})
        names = [j["name"] for j in self.joints]
        self.skeleton = _native.Skeleton(self.joints, limb_priors(names, self.roles))
        self.names: list[str] = self.skeleton.names
        self.parents: list[int | None] = self.skeleton.parents
        self._index = {n: i for i, n in enumerate(self.names)}
        # How the actor maps onto the rig file it came from (None for a built-in actor).
        self.binding = binding

    @classmethod
    def default(cls, stature_m: float = DEFAULT_STATURE_M, mass_kg: float = DEFAULT_MASS_KG) -> Actor:
        """The anthropometric humanoid (``sketchpose/actors/default_actor.json`` names its sources)."""
        return cls(default_joints(stature_m, mass_kg), name="default", roles=DEFAULT_ROLES)

    @classmethod
    def load(
        cls,
        source: str | os.PathLike[str] = "default",
        *,
        unit: str | None = None,
        roles: Mapping[str, str] | str | os.PathLike[str] | None = None,
    ) -> Actor:
        """``"default"``, or the path of a ``.bvh``, ``.glb`` or ``.gltf`` rig (see
        ``sketchpose.rigs``: ``unit`` overrides the detected unit, ``roles`` maps joint
        names to roles, as a dict or a JSON file).

        >>> Actor.load("default").names[:3]
        ['Hips', 'Spine', 'Spine1']
        >>> Actor.load("robot.obj")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        sketchpose.errors.InputError: actor: unknown actor 'robot.obj'; expected 'default' or ...
        """
        # The rig readers (and SciPy) load only for a rig: posing the default actor needs neither.
        from .rigs import is_rig_path, rig_joints

        if str(source) == "default":
            return cls.default()
        if is_rig_path(source):
            joints, binding = rig_joints(source, unit=unit, roles=roles)
            try:
                return cls(joints, name=Path(source).stem, binding=binding)
            except InvalidSkeletonError as e:
                raise RigError(f"{source}: {e.problem}") from None
        raise InputError(
            "actor", f"unknown actor '{source}'; expected 'default' or a .bvh, .glb or .gltf file"
        )

    def __len__(self) -> int:
        return len(self.names)

    def __repr__(self) -> str:
        return f"Actor({self.name!r}, {len(self)} joints, {self.mass_kg:.1f} kg)"

    @property
    def mass_kg(self) -> float:
        return self.skeleton.mass_kg

    def index(self, name: str, field: str = "joint") -> int:
        """The index of joint ``name``; ``UnknownJointError`` naming ``field``, with the closest name."""
        try:
            return self._index[name]
        except KeyError:
            raise UnknownJointError(field, did_you_mean(name, self.names)) from None

    def forward(
        self,
        local_rotations: npt.ArrayLike | None = None,
        root_rotation: npt.ArrayLike | None = None,
        root_translation: npt.ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """World positions ``(n, 3)`` and rotations ``(n, 4)`` ``[x, y, z, w]`` of a pose
        (the rest pose when ``local_rotations`` is None), placed by ``W' = R W + t``."""
        if local_rotations is None:
            local_rotations = [j["rest_rotation"] for j in self.joints]
        f = lambda a: None if a is None else np.asarray(a, dtype=np.float64)  # noqa: E731
        return self.skeleton.forward(f(local_rotations), f(root_rotation), f(root_translation))

    def rest_positions(self) -> FloatArray:
        return self.forward()[0]

    def with_bone_scales(self, scales: Mapping[str, float]) -> Actor:
        """The actor with each named joint's offset (its bone from the parent) times its
        factor, as a drawing's response scales them (``PoseResult.bone_scales``), and the
        centre of mass of a segment whose one bone is scaled moved with it, as the core
        does; masses, rotations and limits are kept.

        >>> actor = Actor.default()
        >>> longer = actor.with_bone_scales({"LeftForeArm": 1.25})
        >>> i = actor.index("LeftForeArm")
        >>> bool(np.allclose(longer.joints[i]["offset"], 1.25 * np.asarray(actor.joints[i]["offset"])))
        True
        """
        joints = [dict(j) for j in self.joints]
        children = [0] * len(joints)
        for p in self.parents:
            if p is not None:
                children[p] += 1
        for name, factor in scales.items():
            i = self.index(name, "bone_scales")
            joints[i]["offset"] = [factor * v for v in self.joints[i]["offset"]]
            p = self.parents[i]
            if p is not None and children[p] == 1:
                joints[p]["com_local"] = [factor * v for v in self.joints[p]["com_local"]]
        return Actor(joints, name=self.name, binding=self.binding, roles=self.roles)

    def with_face_sites(self, on: str = "head") -> Actor:
        """The actor with the face sites (``actors/face.py``) it lacks, as massless fixed
        joints under the joint of role ``on``: ``"head"``, so that face marks turn the
        head, or ``"neck"`` (the chest when there is no neck), rigid with the torso. Placed
        from the rest pose's shoulders and hips; an actor that has them all is returned as
        it is. An actor without the roles is bad input for ``face``."""
        missing = [n for n in FACE_SITES if n not in self.names]
        if not missing:
            return self
        joint_of = role_joints(self.names, self.roles)
        parent_role = on if on in joint_of or on != "neck" else "chest"
        needed = ("l_shoulder", "r_shoulder", "l_hip", "r_hip", parent_role)
        if any(r not in joint_of for r in needed):
            lacking = ", ".join(r for r in needed if r not in joint_of)
            raise InputError(
                "face", f"{self.name} has no {lacking} to put face sites on (name them with --roles)"
            )
        positions, rotations = self.forward()
        at = {r: positions[joint_of[r]] for r in needed}
        mid_shoulder = (at["l_shoulder"] + at["r_shoulder"]) / 2
        torso = mid_shoulder[1] - (at["l_hip"][1] + at["r_hip"][1]) / 2
        parent = joint_of[parent_role]

        def fixed(name: str, offset: np.ndarray) -> dict[str, Any]:
            return {
                "name": name,
                "parent": parent,
                "offset": offset.tolist(),
                "rest_rotation": [0.0, 0.0, 0.0, 1.0],
                "mass_kg": 0.0,
                "com_local": [0.0, 0.0, 0.0],
                "limit": {"type": "fixed"},
                "torso": False,
            }

        joints = [dict(j) for j in self.joints]
        if parent not in self.parents:
            # A joint's bone points at its first child, a leaf's continues its own offset:
            # a leaf head keeps its bone (and so its limit's meaning) through an end joint.
            along = _unrotated(
                self.joints[parent]["rest_rotation"], np.asarray(self.joints[parent]["offset"])
            )
            joints.append(fixed(f"{self.names[parent]}End", 0.1 * along / np.linalg.norm(along)))
        # An offset is in the parent's frame: undo its rest rotation (world_from_joint).
        for name in missing:
            v = mid_shoulder + torso * np.array(FACE_SITES[name]) - positions[parent]
            joints.append(fixed(name, _unrotated(rotations[parent], v)))
        return Actor(joints, name=self.name, binding=self.binding, roles=self.roles)

    def chain(self, effector: str) -> list[str]:
        """The joints whose rotations pose ``effector``, root first."""
        return [self.names[i] for i in self.skeleton.chain(self.index(effector))]

    def to_json(self) -> dict[str, Any]:
        """The actor as ``sketchpose actor default --json`` prints it."""
        positions = self.rest_positions()
        return {
            "name": self.name,
            "mass_kg": self.mass_kg,
            "units": {"length": "m", "mass": "kg", "angle": "rad"},
            "joints": [
                {
                    "name": j["name"],
                    "parent": None if j["parent"] is None else self.names[j["parent"]],
                    "offset": list(j["offset"]),
                    "rest_position": positions[i].tolist(),
                    "rest_rotation": list(j["rest_rotation"]),
                    "segment": {"mass_kg": j["mass_kg"], "com_local": list(j["com_local"])},
                    "limits": j["limit"],
                    "torso": j["torso"],
                }
                for i, j in enumerate(self.joints)
            ],
        }


def _unrotated(xyzw: npt.ArrayLike, v: np.ndarray) -> np.ndarray:
    """``v`` turned by the inverse of the unit quaternion ``[x, y, z, w]``."""
    x, y, z, w = np.asarray(xyzw, dtype=np.float64)
    q = np.array([-x, -y, -z])
    t = 2 * np.cross(q, v)
    return v + w * t + np.cross(q, t)
