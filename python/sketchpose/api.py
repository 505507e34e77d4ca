"""The Python API: actors, orientation and posing, with typed results.

Every result maps onto the request/response JSON, version 1 (``docs/request-v1.md``):
``PoseResult.to_json()`` is exactly what ``sketchpose pose`` writes as ``result.json``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import _native
from .actors.default import DEFAULT_MASS_KG, DEFAULT_STATURE_M, default_joints
from .request import RESPONSE_VERSION, PoseRequest, parse_request

if TYPE_CHECKING:
    from .rigs import RigBinding

FloatArray = npt.NDArray[np.float64]


def _unknown_joint(field: str, name: str, names: Sequence[str]) -> _native.UnknownJointError:
    err = _native.UnknownJointError(f"{field}: unknown joint '{name}'; the actor has {', '.join(names)}")
    err.field = field
    return err


def _input_error(field: str, message: str) -> _native.InputError:
    err = _native.InputError(message)
    err.field = field
    return err


class Actor:
    """A posable skeleton: joint names, hierarchy, rest pose, segments and limits.

    Units are metres, kilograms and radians; the rest pose stands on y = 0 facing +Z.
    """

    def __init__(self, joints: Sequence[Mapping[str, Any]], name: str = "custom") -> None:
        self.name = name
        self.joints: list[dict[str, Any]] = [dict(j) for j in joints]
        self.skeleton = _native.Skeleton(self.joints)
        self.names: list[str] = self.skeleton.names
        self.parents: list[int | None] = self.skeleton.parents
        self._index = {n: i for i, n in enumerate(self.names)}
        self.rig: RigBinding | None = None  # set when the actor comes from a rig file

    @classmethod
    def default(cls, stature_m: float = DEFAULT_STATURE_M, mass_kg: float = DEFAULT_MASS_KG) -> Actor:
        """The anthropometric humanoid (``sketchpose/actors/default_actor.json`` names its sources)."""
        return cls(default_joints(stature_m, mass_kg), name="default")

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
        names to roles, as a dict or a JSON file)."""
        from .rigs import is_rig_path, load_actor

        if str(source) == "default":
            return cls.default()
        if is_rig_path(source):
            return load_actor(source, unit=unit, roles=roles)
        err = _native.InputError(
            f"actor: unknown actor '{source}'; expected 'default' or a .bvh, .glb or .gltf file"
        )
        err.field = "actor"
        raise err

    def __len__(self) -> int:
        return len(self.names)

    def __repr__(self) -> str:
        return f"Actor({self.name!r}, {len(self)} joints, {self.mass_kg:.1f} kg)"

    @property
    def mass_kg(self) -> float:
        return self.skeleton.mass_kg

    def index(self, name: str, field: str = "joint") -> int:
        """The index of joint ``name``; ``UnknownJointError`` (a ``ValueError``) naming ``field``."""
        try:
            return self._index[name]
        except KeyError:
            raise _unknown_joint(field, name, self.names) from None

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

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Orientation:
        return cls(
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

    def project(self, points: npt.ArrayLike) -> FloatArray:
        """Pixels ``(n, 2)`` of world points ``(n, 3)``."""
        p = np.asarray(points, dtype=np.float64)
        h = np.hstack([p, np.ones((len(p), 1))]) @ self.P.T
        return h[:, :2] / h[:, 2:3]

    def to_json(self) -> dict[str, Any]:
        camera: dict[str, Any] = {
            "model": self.camera_model,
            "P": self.P.tolist(),
            "principal_px": list(self.principal_px),
        }
        if self.focal_px is not None:
            camera["focal_px"] = self.focal_px
        if self.scale_px_per_m is not None:
            camera["scale_px_per_m"] = self.scale_px_per_m
        return {
            "camera": camera,
            "root": {"rotation": self.rotation.tolist(), "translation": self.translation.tolist()},
            "residual_px": self.residual_px,
            "residuals_px": self.residuals_px,
        }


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

    def _scores_json(self) -> dict[str, Any]:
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

    def to_json(self) -> dict[str, Any]:
        return self._scores_json()


@dataclass(slots=True)
class Limb:
    """A target's limb: ``chain`` runs from its first rotating joint down to the target;
    ``solutions`` are least work first among those fitting the marks as well as the best."""

    target: str
    chain: list[str]
    solutions: list[LimbSolution]

    def to_json(self) -> dict[str, Any]:
        return {
            "target": self.target,
            "chain": self.chain,
            "solutions": [s.to_json() for s in self.solutions],
        }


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

    def to_json(self) -> dict[str, Any]:
        return {
            **self._scores_json(),
            "limbs": self.limbs,
            "joints": {
                n: {
                    # The root's local frame is the world (its placement folded in).
                    "local_rotation": (self.world_rotations if i == 0 else self.local_rotations)[i].tolist(),
                    "world_rotation": self.world_rotations[i].tolist(),
                    "position": self.positions[i].tolist(),
                }
                for i, n in enumerate(self.names)
            },
        }


@dataclass(slots=True)
class PoseResult:
    """The answer to a request: the chosen orientation, its alternatives, the limbs and
    the full-body solutions (least work first)."""

    orientation: Orientation
    alternatives: list[Orientation]
    limbs: list[Limb]
    solutions: list[Solution]

    def to_json(self) -> dict[str, Any]:
        orientation = self.orientation.to_json()
        orientation["alternatives"] = [a.to_json() for a in self.alternatives]
        return {
            "version": RESPONSE_VERSION,
            "orientation": orientation,
            "solutions": [s.to_json() for s in self.solutions],
            "limbs": [limb.to_json() for limb in self.limbs],
        }


def _joint(actor: Actor, name: str, field: str, i: int) -> int:
    """``actor.index(name, f"{field}[{i}].joint")``, the field formatted only on failure:
    formatting it for every mark cost more than the lookups."""
    index = actor._index.get(name)
    return actor.index(name, f"{field}[{i}].joint") if index is None else index


def _marks(actor: Actor, marks: Sequence[Any], field: str) -> list[tuple[int, float, float]]:
    return [(_joint(actor, m.joint, field, i), float(m.xy[0]), float(m.xy[1])) for i, m in enumerate(marks)]


def pose(
    actor: Actor, request: PoseRequest | Mapping[str, Any] | str | bytes, *, view: int = 0
) -> PoseResult:
    """Orient ``actor`` to the request's torso marks and pose every target's limb.

    ``request`` is a parsed ``PoseRequest`` or anything ``parse_request`` reads (a dict,
    JSON text). Raises a ``ValueError`` subclass naming the field for bad input; a limb
    that cannot reach its mark is a solution with ``converged == False``, not an error.
    ``view`` 0 poses in the orientation sketchpose chooses; ``k > 0`` in its ``k``-th
    alternative (1: the depth-mirrored one), whose place in ``alternatives`` the chosen
    one then takes. A view past the last raises ``InputError`` with field ``view``.
    """
    req = request if isinstance(request, PoseRequest) else parse_request(request)
    if not (isinstance(view, int) and view >= 0):
        raise _input_error("view", f"view: must be an integer >= 0, got {view!r}")
    camera = req.camera
    raw = _native.solve(
        actor.skeleton,
        image_size=(float(req.image.width), float(req.image.height)),
        orient=_marks(actor, req.orient, "orient"),
        targets=[
            (
                _joint(actor, t.joint, "targets", i),
                float(t.xy[0]),
                float(t.xy[1]),
                _marks(actor, t.via, f"targets[{i}].via"),
            )
            for i, t in enumerate(req.targets)
        ],
        camera=camera.model,
        focal_px=camera.focal_px,
        principal_px=None if camera.principal_px is None else tuple(camera.principal_px),
        solutions=req.solutions,
        method=req.method,
        view=view,
    )
    if view > len(raw["alternatives"]):
        views = 1 + len(raw["alternatives"])
        raise _input_error("view", f"view: no view {view}; these marks give {views} (0 to {views - 1})")
    return _result(actor, raw)


def orient(
    actor: Actor,
    marks: Mapping[str, tuple[float, float]],
    *,
    image_size: tuple[int, int],
    camera: str = "weak-perspective",
    focal_px: float | None = None,
) -> list[Orientation]:
    """Orientation hypotheses for torso ``marks`` (joint name -> pixel), the chosen one
    first, then its alternatives (the depth-mirrored view among them)."""
    req: dict[str, Any] = {
        "version": 1,
        "image": {"width": image_size[0], "height": image_size[1]},
        "camera": {"model": camera} | ({} if focal_px is None else {"focal_px": focal_px}),
        "orient": [{"joint": j, "xy": list(xy)} for j, xy in marks.items()],
        "solutions": 1,
    }
    result = pose(actor, req)
    return [result.orientation, *result.alternatives]


def _scores(k: int, s: Mapping[str, Any]) -> tuple[Any, ...]:
    """The ``_Scored`` fields, in order, of the ``k``-th native solution dict."""
    return (
        k + 1,
        s["work_j"],
        s["net_potential_j"],
        s["error_px"],
        s["converged"],
        s["iterations"],
        s["time_us"],
    )


def _result(actor: Actor, raw: Mapping[str, Any]) -> PoseResult:
    names = actor.names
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
        orientation=Orientation._from_native(raw["orientation"]),
        alternatives=[Orientation._from_native(a) for a in raw["alternatives"]],
        limbs=limbs,
        solutions=solutions,
    )
