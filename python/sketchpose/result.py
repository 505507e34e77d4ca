"""Typed results of a solve: NumPy arrays in dataclasses, read from the native answer once.

``PoseResult.to_response()`` is the response JSON (``sketchpose.response``) that
``sketchpose pose`` writes as ``result.json`` and the server answers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import response as v1

__all__ = ["Limb", "LimbSolution", "Orientation", "PoseResult", "Solution", "from_native"]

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

    def _fields(self) -> dict[str, Any]:
        camera = v1.Camera.model_construct(
            model=self.camera_model,
            P=self.P.tolist(),
            principal_px=list(self.principal_px),
            focal_px=self.focal_px,
            scale_px_per_m=self.scale_px_per_m,
        )
        root = v1.Root.model_construct(rotation=self.rotation.tolist(), translation=self.translation.tolist())
        return {
            "camera": camera,
            "root": root,
            "residual_px": self.residual_px,
            "residuals_px": self.residuals_px,
        }

    def to_response(self) -> v1.Orientation:
        return v1.Orientation.model_construct(**self._fields())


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

    def _scores(self) -> dict[str, Any]:
        return {
            "rank": self.rank,
            "work_j": self.work_j,
            "net_potential_j": self.net_potential_j,
            "error_px": self.error_px,
            "converged": self.converged,
            "iterations": self.iterations,
            "time_us": self.time_us,
        }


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

    def to_response(self) -> v1.Limb:
        return v1.Limb.model_construct(
            target=self.target,
            chain=self.chain,
            solutions=[v1.LimbSolution.model_construct(**s._scores()) for s in self.solutions],
        )


@dataclass(slots=True)
class Solution(_Scored):
    """A full-body pose; arrays are indexed like ``names``.

    ``local_rotations`` are relative to the parent (the root's to the model frame, which
    the orientation places); ``world_rotations`` and ``positions`` are in the world.
    """

    limbs: dict[str, int]
    names: list[str]
    local_rotations: FloatArray
    world_rotations: FloatArray
    positions: FloatArray

    def to_response(self) -> v1.Solution:
        # The root's local frame is the world (its placement folded in).
        local = [self.world_rotations[0].tolist(), *self.local_rotations[1:].tolist()]
        world = self.world_rotations.tolist()
        positions = self.positions.tolist()
        joints = {
            n: v1.JointPose.model_construct(
                local_rotation=local[i], world_rotation=world[i], position=positions[i]
            )
            for i, n in enumerate(self.names)
        }
        return v1.Solution.model_construct(**self._scores(), limbs=self.limbs, joints=joints)


@dataclass(slots=True)
class PoseResult:
    """The answer to a request: the chosen orientation, its alternatives, the limbs and
    the full-body solutions (least work first)."""

    orientation: Orientation
    alternatives: list[Orientation]
    limbs: list[Limb]
    solutions: list[Solution]

    def to_response(self, *, limb_poses: bool = False) -> v1.PoseResponse:
        """The response v1; ``limb_poses`` adds each limb solution's chain rotations."""
        orientation = v1.ChosenOrientation.model_construct(
            **self.orientation._fields(), alternatives=[a.to_response() for a in self.alternatives]
        )
        poses = None
        if limb_poses:
            poses = [
                [dict(zip(limb.chain[:-1], s.local_rotations.tolist(), strict=True)) for s in limb.solutions]
                for limb in self.limbs
            ]
        return v1.PoseResponse.model_construct(
            version=v1.RESPONSE_VERSION,
            orientation=orientation,
            solutions=[s.to_response() for s in self.solutions],
            limbs=[limb.to_response() for limb in self.limbs],
            limb_poses=poses,
        )

    def to_json(self) -> dict[str, Any]:
        """The response v1 as plain JSON data (what ``result.json`` holds)."""
        return self.to_response().model_dump(mode="json", exclude_none=True)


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


def from_native(names: Sequence[str], raw: Mapping[str, Any]) -> PoseResult:
    """The typed result of ``_native.solve``'s answer for an actor with joints ``names``."""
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
            {limb.target: pick + 1 for limb, pick in zip(limbs, s["limbs"], strict=True)},
            names,
            s["local_rotations"],
            s["world_rotations"],
            s["positions"],
        )
        for k, s in enumerate(raw["solutions"])
    ]
    return PoseResult(
        orientation=_orientation(raw["orientation"]),
        alternatives=[_orientation(a) for a in raw["alternatives"]],
        limbs=limbs,
        solutions=solutions,
    )
