"""The response JSON contract, version 1: the one definition of what a solve answers.

These pydantic models define what ``sketchpose pose`` writes as ``result.json`` and what
``POST /api/pose`` answers: they are its OpenAPI response schema and, through their JSON
schema, the web app's ``web/src/wire.gen.ts`` (``make types``). ``PoseResult.to_json()``
builds that JSON as plain data in their shape (five times faster than through their
constructors; the tests validate every solve's JSON against them), and
``PoseResponse.model_validate`` checks a response read from elsewhere, including that
quaternions are unit length and that solutions are ranked (``docs/request-v1.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, StrictBool, StrictInt, model_validator
from typing_extensions import TypeAliasType

__all__ = [
    "MAX_BONE_SCALE",
    "MIN_BONE_SCALE",
    "RESPONSE_VERSION",
    "Camera",
    "ChosenOrientation",
    "JointPose",
    "Limb",
    "LimbSolution",
    "Orientation",
    "Plausibility",
    "PoseResponse",
    "Proportions",
    "Root",
    "Scores",
    "Solution",
    "TorsoStart",
]

RESPONSE_VERSION = 1

_UNIT_TOLERANCE = 1e-6


def _unit(q: list[float]) -> list[float]:
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) > _UNIT_TOLERANCE:
        raise ValueError(f"must be a unit quaternion, its norm is {norm:.9g}")
    return q


_Finite = Annotated[float, Field(allow_inf_nan=False)]
_NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
# Named aliases (TypeAliasType) so that the JSON schema, and the web app's types, name them.
Quaternion = TypeAliasType(
    "Quaternion", Annotated[list[_Finite], Field(min_length=4, max_length=4), AfterValidator(_unit)]
)
"""``[x, y, z, w]``, unit length."""
Vec3 = TypeAliasType("Vec3", Annotated[list[_Finite], Field(min_length=3, max_length=3)])
"""``[x, y, z]`` in metres (world +Y up)."""

_CONFIG = ConfigDict(extra="forbid")


class Camera(BaseModel):
    """The recovered camera: ``pixel ~ P [X, Y, Z, 1]``. A weak-perspective camera has
    ``scale_px_per_m``, a perspective one ``focal_px``."""

    model_config = _CONFIG

    model: Literal["weak-perspective", "perspective"]
    P: Annotated[
        list[Annotated[list[_Finite], Field(min_length=4, max_length=4)]], Field(min_length=3, max_length=3)
    ]
    principal_px: Annotated[list[_Finite], Field(min_length=2, max_length=2)]
    focal_px: Annotated[float, Field(gt=0)] | None = None
    scale_px_per_m: Annotated[float, Field(gt=0)] | None = None

    @model_validator(mode="after")
    def _intrinsic_of_its_model(self) -> Camera:
        needed, other = ("focal_px", "scale_px_per_m")[:: 1 if self.model == "perspective" else -1]
        if getattr(self, needed) is None or getattr(self, other) is not None:
            raise ValueError(f"a {self.model} camera has {needed} and not {other}")
        last = self.P[2]
        if self.model == "weak-perspective" and (
            last[3] == 0 or any(abs(v) > 1e-9 * abs(last[3]) for v in last[:3])
        ):
            raise ValueError("a weak-perspective camera is affine: the last row of P is [0, 0, 0, w], w != 0")
        return self


class Root(BaseModel):
    """The root map ``W' = R W + t`` that places the rest pose (model frame) in the world."""

    model_config = _CONFIG

    rotation: Quaternion
    translation: Vec3


class Orientation(BaseModel):
    """A view of the torso marks: its camera, root map and reprojection residuals (px)."""

    model_config = _CONFIG

    camera: Camera
    root: Root
    residual_px: _NonNegative
    residuals_px: Annotated[list[_NonNegative], Field(min_length=1)]


ViewChoice = Literal["fits-best", "limbs-fit-better", "less-work", "more-upright", "requested"]
"""Why the orientation posed was chosen: it fits the torso marks best; another fits them
better, but here the limbs reach their marks with less squared pixel error (all marks
together); it fits all marks as well, with less work; as well, as much work, and more
upright; or the request asked for this view."""


class ChosenOrientation(Orientation):
    """The orientation posed, with the others these marks allow (the depth mirror first),
    and why it was chosen (``chosen_because``), which matters where an alternative's
    ``residual_px`` is smaller."""

    alternatives: list[Orientation]
    chosen_because: ViewChoice


MIN_BONE_SCALE, MAX_BONE_SCALE = 0.6, 1.4
"""The range a drawing scales a bone by (the core's ``MIN_BONE_SCALE``/``MAX_BONE_SCALE``)."""


class Proportions(BaseModel):
    """Whose bone lengths the pose has: ``"actor"`` (kept exactly), ``"drawing"`` or
    ``"stretch"`` (only lengthened), with ``bone_scales`` naming each joint whose bone (from
    its parent) was scaled, by what factor (0.6 to 1.4, at least 1 when stretched); the
    joint positions are of the scaled bones."""

    model_config = _CONFIG

    mode: Literal["actor", "drawing", "stretch"]
    bone_scales: dict[str, Annotated[float, Field(ge=MIN_BONE_SCALE, le=MAX_BONE_SCALE)]]


class TorsoStart(BaseModel):
    """How the torso was posed before the limbs: ``mode`` (``"flexible"``: the spine and
    clavicles bent onto the torso marks; ``"rigid"``: at rest, as asked or because the
    rig has nothing to bend, said in ``note``) and the torso marks' RMS reprojection
    distance in that start pose (px)."""

    model_config = _CONFIG

    mode: Literal["flexible", "rigid"]
    residual_px: _NonNegative
    note: str | None = None


class Scores(BaseModel):
    """What every solution, a limb's or the whole body's, reports about itself."""

    model_config = _CONFIG

    rank: Annotated[StrictInt, Field(ge=1)]
    work_j: _NonNegative
    net_potential_j: _Finite
    error_px: _NonNegative
    converged: StrictBool
    iterations: Annotated[StrictInt, Field(ge=0)]
    time_us: _NonNegative


def _check_ranked(solutions: Sequence[Scores], cost: Callable[[Any], float] = lambda s: s.work_j) -> None:
    """Ranks count 1, 2, ...; those that fit the marks as well as the best (within 1 px or
    10 %) come first, least ``cost`` (work) first, then the others, least cost first."""
    best = min((s.error_px for s in solutions), default=0.0)

    def key(s: Scores) -> tuple[bool, float]:
        return (s.error_px > best + max(1.0, 0.1 * best), cost(s))

    for i, s in enumerate(solutions):
        if s.rank != i + 1:
            raise ValueError(f"solution {i} has rank {s.rank}; ranks count 1, 2, ... in order")
        if i and key(s) < key(solutions[i - 1]):
            raise ValueError(f"solution {i} is ranked after a worse one (by fit, then its cost)")


class LimbSolution(Scores):
    """One configuration of one limb."""


class Limb(BaseModel):
    """A target's limb: ``chain`` runs from its first rotating joint down to ``target``."""

    model_config = _CONFIG

    target: str
    chain: Annotated[list[str], Field(min_length=1)]
    solutions: Annotated[list[LimbSolution], Field(min_length=1)]

    @model_validator(mode="after")
    def _consistent(self) -> Limb:
        if self.chain[-1] != self.target:
            raise ValueError(f"chain must end with the target {self.target!r}")
        _check_ranked(list(self.solutions))
        return self


class JointPose(BaseModel):
    """A joint of a full-body pose: rotation relative to its parent (the root's: the
    world), world rotation and world position."""

    model_config = _CONFIG

    local_rotation: Quaternion
    world_rotation: Quaternion
    position: Vec3


class Plausibility(BaseModel):
    """Why a full-body pose ranks where it does (``docs/algorithms.md``, "Plausibility"),
    joules: the centre of mass outside the feet's support (``balance_j``), segments
    overlapping (``intersection_j``), joints away from their neutral (``comfort_j``) and
    limbs held as people seldom hold them (``prior_j``, the learned pose prior; 0 for an
    actor without one), each in the units of work; ``score_j`` is their sum with ``work_j``, the key that
    ranks the solutions when the request ranks by plausibility."""

    model_config = _CONFIG

    balance_j: _NonNegative
    intersection_j: _NonNegative
    comfort_j: _NonNegative
    prior_j: _NonNegative = 0.0
    score_j: _NonNegative


class Solution(Scores):
    """A full-body pose: why it ranks where it does, each target's limb solution (its
    rank) and every joint."""

    plausibility: Plausibility
    limbs: dict[str, Annotated[StrictInt, Field(ge=1)]]
    joints: Annotated[dict[str, JointPose], Field(min_length=1)]
    face_px: _NonNegative | None = None
    """With face marks: the face sites' root mean square distance from them after the head
    turned, pixels (not part of ``error_px``)."""


LimbPoses = list[list[dict[str, Quaternion]]]
"""``[limb][rank - 1][joint]``: each limb solution's chain rotations (local)."""


class PoseResponse(BaseModel):
    """The answer to a request (version 1). ``limb_poses`` is outside v1: the server adds
    it when asked (``?limb_poses=true``), so a page can combine limb choices that no
    full-body solution holds."""

    model_config = _CONFIG

    version: Literal[1]
    rank_by: Literal["plausibility", "work"]
    orientation: ChosenOrientation
    proportions: Proportions
    solutions: Annotated[list[Solution], Field(min_length=1)]
    limbs: list[Limb]
    torso: TorsoStart | None = None
    limb_poses: LimbPoses | None = None

    @model_validator(mode="after")
    def _consistent(self) -> PoseResponse:
        for i, s in enumerate(self.solutions):
            p = s.plausibility
            total = s.work_j + p.balance_j + p.intersection_j + p.comfort_j + p.prior_j
            if abs(p.score_j - total) > 1e-9 * max(1.0, abs(total)):
                raise ValueError(f"solutions[{i}].plausibility.score_j must be work_j plus its terms")
        if self.rank_by == "plausibility":
            _check_ranked(self.solutions, lambda s: s.plausibility.score_j)
        else:
            _check_ranked(self.solutions)
        sizes = {limb.target: len(limb.solutions) for limb in self.limbs}
        if len(sizes) != len(self.limbs):
            raise ValueError("a target appears twice in limbs")
        names = set(self.solutions[0].joints)
        for i, s in enumerate(self.solutions):
            if s.limbs.keys() != sizes.keys() or any(r > sizes[t] for t, r in s.limbs.items()):
                raise ValueError(f"solutions[{i}].limbs must pick one existing solution per limb")
            if set(s.joints) != names:
                raise ValueError(f"solutions[{i}].joints must name the same joints as solutions[0]")
        if not set(self.proportions.bone_scales) <= names:
            raise ValueError("proportions.bone_scales must name joints of the solutions")
        if self.proportions.mode == "actor" and self.proportions.bone_scales:
            raise ValueError("the actor's proportions scale no bones")
        if self.limb_poses is not None and [len(p) for p in self.limb_poses] != list(sizes.values()):
            raise ValueError("limb_poses must hold one entry per limb solution")
        return self
