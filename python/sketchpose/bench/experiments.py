"""Random posing experiments on the default actor: a chain, a start pose within the limits,
a camera, and a target pixel that a random feasible pose reaches (or, for a "sketch-like"
target, the same pose of a skeleton whose bones are up to 15 % off)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .. import _native
from ..actor import Actor

if TYPE_CHECKING:
    from .._native import _ChainProblem

FloatArray = npt.NDArray[np.float64]

# Chains of the default actor, rotating joints root first and the effector ("{s}" is the
# side): 3 to 6 joints counting the effector, the longest parent chains this actor has.
CHAINS: dict[str, tuple[tuple[str, ...], str]] = {
    "arm": (("{s}Arm", "{s}ForeArm"), "{s}Hand"),
    "shoulder+arm": (("{s}Shoulder", "{s}Arm", "{s}ForeArm"), "{s}Hand"),
    "leg": (("{s}UpLeg", "{s}Leg"), "{s}Foot"),
    "leg+foot": (("{s}UpLeg", "{s}Leg", "{s}Foot"), "{s}ToeBase"),
    "spine+arm": (("Spine1", "{s}Shoulder", "{s}Arm", "{s}ForeArm"), "{s}Hand"),
    "spine+spine+arm": (("Spine", "Spine1", "{s}Shoulder", "{s}Arm", "{s}ForeArm"), "{s}Hand"),
}
SKETCH_SHARE = 0.3
"""Share of sketch-like targets: proportions off by up to ``SKETCH_SPREAD``."""
SKETCH_SPREAD = 0.15
MAX_TURN_RAD = 1.5
"""Random rotations turn by up to this angle before the projection onto the limits."""
PRINCIPAL_PX = (320.0, 240.0)


@dataclass(frozen=True)
class Experiment:
    index: int
    chain_name: str
    chain: list[int]
    effector: int
    sketch: bool
    camera: str
    intrinsic: float
    root_rotation: FloatArray
    root_translation: FloatArray
    start: FloatArray
    pixel: tuple[float, float]

    @property
    def joints(self) -> int:
        """Joints in the chain, the effector included."""
        return len(self.chain) + 1

    def problem(self, *, max_iterations: int, tolerance: float) -> _ChainProblem:
        """This experiment as the problem ``_native.solve_chain`` poses."""
        return {
            "chain": self.chain,
            "effector": self.effector,
            "local_rotations": self.start,
            "root_rotation": self.root_rotation,
            "root_translation": self.root_translation,
            "camera": self.camera,
            "intrinsic": self.intrinsic,
            "principal_px": PRINCIPAL_PX,
            "pixel": self.pixel,
            "max_iterations": max_iterations,
            "tolerance": tolerance,
        }


def qmul(a: FloatArray, b: FloatArray) -> FloatArray:
    """Quaternion product ``a * b``, ``[x, y, z, w]``."""
    (x1, y1, z1, w1), (x2, y2, z2, w2) = a, b
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.array([*(a * math.sin(angle / 2)), math.cos(angle / 2)])


def rotate(q: FloatArray, v: FloatArray) -> FloatArray:
    u, w = q[:3], q[3]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def project(camera: str, intrinsic: float, point: FloatArray) -> tuple[float, float]:
    """The pixel of a world point (``docs/conventions.md``: camera along -Z, image y down)."""
    x, y, z = point
    if camera == "weak-perspective":
        u, v = intrinsic * x, intrinsic * y
    else:
        u, v = intrinsic * x / -z, intrinsic * y / -z
    return (PRINCIPAL_PX[0] + u, PRINCIPAL_PX[1] - v)


def resolve_chain(actor: Actor, name: str, side: str) -> tuple[list[int], int]:
    joints, effector = CHAINS[name]
    return [actor.index(j.format(s=side)) for j in joints], actor.index(effector.format(s=side))


def random_rotation(rng: np.random.Generator, max_angle: float) -> FloatArray:
    axis = rng.normal(size=3)
    return axis_angle(axis, rng.uniform(0.0, max_angle))


def random_pose(rng: np.random.Generator, actor: Actor, chain: list[int]) -> FloatArray:
    """Rest rotations, with the chain's joints turned at random and projected onto their limits."""
    locals_ = np.array([j["rest_rotation"] for j in actor.joints], dtype=np.float64)
    for j in chain:
        locals_[j] = qmul(locals_[j], random_rotation(rng, MAX_TURN_RAD))
    return _native.project_limits(actor.skeleton, locals_)


def scaled(actor: Actor, chain: list[int], effector: int, rng: np.random.Generator) -> Actor:
    """The actor with each bone of the chain (below its root) off by up to ``SKETCH_SPREAD``."""
    joints = [dict(j) for j in actor.joints]
    for j in [*chain[1:], effector]:
        joints[j]["offset"] = list(
            np.asarray(joints[j]["offset"]) * rng.uniform(1 - SKETCH_SPREAD, 1 + SKETCH_SPREAD)
        )
    return Actor(joints, name="sketch")


def make_experiments(actor: Actor, count: int, seed: int) -> list[Experiment]:
    """``count`` experiments, the same for the same seed: chains cycled in order, sides,
    views, cameras and poses drawn from ``numpy.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    centre = actor.rest_positions()[actor.index("Spine1")]
    names = list(CHAINS)
    out = []
    for i in range(count):
        name = names[i % len(names)]
        chain, effector = resolve_chain(actor, name, str(rng.choice(["Left", "Right"])))
        # A random view: the camera is fixed, so the actor turns (yaw, then pitch).
        rotation = qmul(
            axis_angle(np.array([1.0, 0.0, 0.0]), rng.uniform(-0.4, 0.4)),
            axis_angle(np.array([0.0, 1.0, 0.0]), rng.uniform(0.0, 2 * math.pi)),
        )
        perspective = bool(rng.random() < 0.5)
        depth = rng.uniform(3.0, 6.0) if perspective else 0.0
        translation = np.array([0.0, 0.0, -depth]) - rotate(rotation, centre)
        camera = "perspective" if perspective else "weak-perspective"
        intrinsic = float(rng.uniform(800.0, 1400.0) if perspective else rng.uniform(150.0, 400.0))
        start = random_pose(rng, actor, chain)
        goal = random_pose(rng, actor, chain)
        sketch = bool(rng.random() < SKETCH_SHARE)
        body = scaled(actor, chain, effector, rng) if sketch else actor
        positions, _ = body.forward(goal, rotation, translation)
        out.append(
            Experiment(
                index=i,
                chain_name=name,
                chain=chain,
                effector=effector,
                sketch=sketch,
                camera=camera,
                intrinsic=intrinsic,
                root_rotation=rotation,
                root_translation=translation,
                start=start,
                pixel=project(camera, intrinsic, positions[effector]),
            )
        )
    return out
