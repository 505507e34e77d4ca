"""Typed results of a solve: NumPy arrays in dataclasses, read from the native answer once.

``PoseResult.to_json()`` is the response v1 that ``sketchpose pose`` writes as
``result.json`` and the server answers; ``to_response()`` is the same as the validated
pydantic model of ``sketchpose.response``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import response as v1

__all__ = [
    "Limb",
    "LimbSolution",
    "Orientation",
    "Plausibility",
    "PoseResult",
    "Solution",
    "TorsoStart",
    "from_native",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(slots=True)
class Orientation:
    """A recovered view: ``W' = R W + t`` maps the rest pose (model frame) into the world."""

    rotation: FloatArray
    translation: FloatArray
    camera_model: str
    P: FloatArray
    principal_px: tuple[float, float]
    scale_px_per_m: float | None
    focal_px: float | None
    residuals_px: list[float]
    residual_px: float
    iterations: int
    converged: bool

    def project(self, points: npt.ArrayLike) -> FloatArray:
        """Pixels ``(n, 2)`` of world points ``(n, 3)``."""
        p = np.asarray(points, dtype=np.float64)
        h = np.hstack([p, np.ones((len(p), 1))]) @ self.P.T
        return h[:, :2] / h[:, 2:3]


@dataclass(slots=True)
class _Scored:
    """What every solution, a limb's or the whole body's, reports about itself."""

    rank: int
    work_j: float
    net_potential_j: float
    error_px: float
    converged: bool
    iterations: int
    time_us: float


@dataclass(slots=True)
class LimbSolution(_Scored):
    """One configuration of one limb; ``local_rotations`` are its chain joints'."""

    local_rotations: FloatArray


@dataclass(slots=True)
class Limb:
    """A target's limb: ``chain`` runs from its first rotating joint down to the target;
    ``solutions`` are least work first among those fitting the marks as well as the best."""

    target: str
    chain: list[str]
    solutions: list[LimbSolution]


@dataclass(slots=True)
class Plausibility:
    """Why a full-body pose ranks where it does, joules: the terms that add to its work
    (``docs/algorithms.md``, "Plausibility"); ``score_j`` is the sum with the work, the
    key that ranks solutions when the request ranks by plausibility."""

    balance_j: float
    intersection_j: float
    comfort_j: float
    prior_j: float
    score_j: float


@dataclass(slots=True)
class Solution(_Scored):
    """A full-body pose; arrays are indexed like ``names``.

    ``local_rotations`` are relative to the parent (the root's to the model frame, which
    the orientation places); ``world_rotations`` and ``positions`` are in the world.
    ``face_px``: with face marks, the face sites' root mean square distance from them
    after the head turned (pixels).
    """

    plausibility: Plausibility
    limbs: dict[str, int]
    names: list[str]
    local_rotations: FloatArray
    world_rotations: FloatArray
    positions: FloatArray
    face_px: float | None = None


@dataclass(slots=True)
class TorsoStart:
    """How the torso was posed before the limbs: ``mode`` (``"flexible"`` or ``"rigid"``),
    the torso marks' RMS reprojection distance in that start pose (px), and why a
    flexible request was posed rigid (``note``)."""

    mode: str
    residual_px: float
    note: str | None


@dataclass(slots=True)
class PoseResult:
    """The answer to a request: the chosen orientation, its alternatives, the limbs and
    the full-body solutions (ranked by ``rank_by``: ``"work"``, or ``"plausibility"``,
    ``Plausibility.score_j``), the best first."""

    orientation: Orientation
    alternatives: list[Orientation]
    limbs: list[Limb]
    solutions: list[Solution]
    #: Why ``orientation`` was chosen (``response.ViewChoice``).
    chosen_because: str
    #: ``"actor"``, ``"drawing"`` or ``"stretch"``.
    proportions: str
    #: The joints whose bone (from the parent) was scaled, and the factor.
    bone_scales: dict[str, float]
    rank_by: str
    torso: TorsoStart

    def to_json(self, *, limb_poses: bool = False) -> dict[str, Any]:
        """The response v1 as plain JSON data: what ``result.json`` holds and the server
        sends. ``limb_poses`` adds each limb solution's chain rotations (outside v1)."""
        return _response_json(self, limb_poses)

    def to_response(self, *, limb_poses: bool = False) -> v1.PoseResponse:
        """The response v1 as its validated pydantic model."""
        return v1.PoseResponse.model_validate(self.to_json(limb_poses=limb_poses))


# The JSON is built as plain data in one place, in the shape of ``sketchpose.response``'s
# models (the tests validate every solve's JSON against them): building it through the
# models' constructors cost 210 us for the demo, five times a plain build.


def _scores_json(s: _Scored) -> dict[str, Any]:
    return {
        "rank": s.rank,
        "work_j": s.work_j,
        "net_potential_j": s.net_potential_j,
        "error_px": s.error_px,
        "converged": s.converged,
        "iterations": s.iterations,
        "time_us": s.time_us,
    }


def _orientation_json(o: Orientation) -> dict[str, Any]:
    camera: dict[str, Any] = {
        "model": o.camera_model,
        "P": o.P.tolist(),
        "principal_px": list(o.principal_px),
    }
    if o.focal_px is not None:
        camera["focal_px"] = o.focal_px
    if o.scale_px_per_m is not None:
        camera["scale_px_per_m"] = o.scale_px_per_m
    return {
        "camera": camera,
        "root": {"rotation": o.rotation.tolist(), "translation": o.translation.tolist()},
        "residual_px": o.residual_px,
        "residuals_px": o.residuals_px,
    }


def _solution_json(s: Solution) -> dict[str, Any]:
    # The root's local frame is the world (its placement folded in).
    local = [s.world_rotations[0].tolist(), *s.local_rotations[1:].tolist()]
    world = s.world_rotations.tolist()
    positions = s.positions.tolist()
    joints = {
        n: {"local_rotation": local[i], "world_rotation": world[i], "position": positions[i]}
        for i, n in enumerate(s.names)
    }
    p = s.plausibility
    terms = {
        "balance_j": p.balance_j,
        "intersection_j": p.intersection_j,
        "comfort_j": p.comfort_j,
        "prior_j": p.prior_j,
        "score_j": p.score_j,
    }
    face = {} if s.face_px is None else {"face_px": s.face_px}
    return {**_scores_json(s), "plausibility": terms, "limbs": s.limbs, "joints": joints, **face}


def _response_json(result: PoseResult, limb_poses: bool) -> dict[str, Any]:
    orientation = _orientation_json(result.orientation)
    orientation["alternatives"] = [_orientation_json(a) for a in result.alternatives]
    orientation["chosen_because"] = result.chosen_because
    body: dict[str, Any] = {
        "version": v1.RESPONSE_VERSION,
        "rank_by": result.rank_by,
        "orientation": orientation,
        "proportions": {"mode": result.proportions, "bone_scales": dict(result.bone_scales)},
        "solutions": [_solution_json(s) for s in result.solutions],
        "limbs": [
            {
                "target": limb.target,
                "chain": limb.chain,
                "solutions": [_scores_json(s) for s in limb.solutions],
            }
            for limb in result.limbs
        ],
        "torso": {"mode": result.torso.mode, "residual_px": result.torso.residual_px},
    }
    if result.torso.note is not None:
        body["torso"]["note"] = result.torso.note
    if limb_poses:
        body["limb_poses"] = [
            [dict(zip(limb.chain[:-1], s.local_rotations.tolist(), strict=True)) for s in limb.solutions]
            for limb in result.limbs
        ]
    return body


def _orientation(d: Mapping[str, Any]) -> Orientation:
    return Orientation(
        rotation=d["rotation"],
        translation=d["translation"],
        camera_model=d["camera_model"],
        P=d["P"],
        principal_px=tuple(d["principal_px"]),
        scale_px_per_m=d.get("scale_px_per_m"),
        focal_px=d.get("focal_px"),
        residuals_px=list(d["residuals_px"]),
        residual_px=d["residual_px"],
        iterations=d["iterations"],
        converged=d["converged"],
    )


def _scores(k: int, s: Mapping[str, Any]) -> tuple[Any, ...]:
    """The ``_Scored`` fields, in order, of the ``k``-th native solution."""
    return (
        k + 1,
        s["work_j"],
        s["net_potential_j"],
        s["error_px"],
        s["converged"],
        s["iterations"],
        s["time_us"],
    )


def _plausibility(s: Mapping[str, Any]) -> Plausibility:
    p = s["plausibility"]
    b, i, c, r = p["balance_j"], p["intersection_j"], p["comfort_j"], p["prior_j"]
    return Plausibility(b, i, c, r, s["work_j"] + b + i + c + r)


def from_native(names: Sequence[str], raw: Mapping[str, Any], proportions: str, rank_by: str) -> PoseResult:
    """The typed result of ``_native.solve``'s answer for an actor with joints ``names``,
    posed with ``proportions``, its solutions ranked by ``rank_by``."""
    names = list(names)
    limbs = [
        Limb(
            target=names[limb["target"]],
            chain=[*(names[j] for j in limb["chain"]), names[limb["target"]]],
            solutions=[
                LimbSolution(*_scores(k, s), s["local_rotations"]) for k, s in enumerate(limb["solutions"])
            ],
        )
        for limb in raw["limbs"]
    ]
    solutions = [
        Solution(
            *_scores(k, s),
            _plausibility(s),
            {limb.target: pick + 1 for limb, pick in zip(limbs, s["limbs"], strict=True)},
            names,
            s["local_rotations"],
            s["world_rotations"],
            s["positions"],
            s["face_px"],
        )
        for k, s in enumerate(raw["solutions"])
    ]
    return PoseResult(
        orientation=_orientation(raw["orientation"]),
        alternatives=[_orientation(a) for a in raw["alternatives"]],
        limbs=limbs,
        solutions=solutions,
        chosen_because=raw["choice"],
        proportions=proportions,
        bone_scales={names[j]: float(f) for j, f in enumerate(raw["bone_scales"]) if f != 1.0},
        rank_by=rank_by,
        torso=TorsoStart(raw["torso"]["mode"], raw["torso"]["residual_px"], raw["torso"]["note"]),
    )
