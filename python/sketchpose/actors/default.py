"""The bundled default actor: an adult male humanoid built from anthropometric tables.

The data, with their sources, live in ``default_actor.json`` beside this module: joint
positions as fractions of stature, de Leva (1996) segment masses and centres of mass, and
joint limits in degrees. This module only scales them to a stature and a mass and
converts them to the units every boundary uses (metres, kilograms, radians).

Frames: right-handed world, +Y up, gravity along -Y. The rest pose is a T-pose standing on
the floor (y = 0), facing +Z, the actor's left side towards +X, arms straight out along
+-X with palms down, legs straight down, feet forward. Every joint frame is aligned with
the world in the rest pose, so all rest rotations are the identity.
"""

from __future__ import annotations

import json
import math
import numbers
from pathlib import Path

import numpy as np

from ..errors import InvalidNumberError

__all__ = ["DATA_PATH", "DEFAULT_MASS_KG", "DEFAULT_ROLES", "DEFAULT_STATURE_M", "default_joints"]

DATA_PATH = Path(__file__).with_name("default_actor.json")
"""The anthropometric table (fractions of stature, degrees, sources)."""

DEFAULT_ROLES = {
    "Hips": "pelvis",
    "Spine": "spine",
    "Spine1": "chest",
    "Neck": "neck",
    "Head": "head",
    **{
        f"{side}{joint}": f"{s}_{role}"
        for side, s in (("Left", "l"), ("Right", "r"))
        for joint, role in (
            ("Shoulder", "clavicle"),
            ("Arm", "shoulder"),
            ("ForeArm", "elbow"),
            ("Hand", "wrist"),
            ("UpLeg", "hip"),
            ("Leg", "knee"),
            ("Foot", "ankle"),
            ("ToeBase", "toe"),
        )
    },
}
"""The default actor's joints' body roles (``rigs.roles``), as its names give them."""

DEFAULT_STATURE_M = 1.75
DEFAULT_MASS_KG = 73.0

_STATURE_RANGE_M = (0.5, 2.5)
_MASS_RANGE_KG = (10.0, 300.0)


def default_joints(stature_m: float = DEFAULT_STATURE_M, mass_kg: float = DEFAULT_MASS_KG) -> list[dict]:
    """The default actor's joints for a person of `stature_m` metres and `mass_kg` kilograms.

    Returns one dict per joint, parents before children (the root, ``Hips``, first), with
    the keys:

    - ``name``: the CMU/Mixamo joint name.
    - ``parent``: the parent's index in the list, or ``None`` for the root.
    - ``offset``: ``[x, y, z]`` metres, the joint's rest position in its parent's frame;
      for the root, its rest position in the world (mid-hip, above the origin).
    - ``rest_rotation``: ``[x, y, z, w]``, always ``[0, 0, 0, 1]`` for this actor.
    - ``mass_kg``: the mass of the de Leva segment the joint carries; the masses sum to
      `mass_kg`.
    - ``com_local``: ``[x, y, z]`` metres, that segment's centre of mass in the joint's
      own frame (``[0, 0, 0]`` for massless joints).
    - ``limit``: in radians, one of ``{"type": "free"}``, ``{"type": "fixed"}``,
      ``{"type": "ball", "axis", "ref", "swing": [a1, a2], "twist": [min, max]}`` or
      ``{"type": "hinge", "axis", "range": [min, max]}``, in the joint's rest frame (see
      the ``conventions`` of ``default_actor.json``). Axes are unit vectors and a cone's
      ``ref`` is perpendicular to its ``axis``.
    - ``torso``: whether the joint belongs to the rigid torso used for orientation.

    Raises `ValueError` unless 0.5 <= `stature_m` <= 2.5 and 10 <= `mass_kg` <= 300.
    """
    stature = _checked("stature_m", stature_m, _STATURE_RANGE_M, "m")
    mass = _checked("mass_kg", mass_kg, _MASS_RANGE_KG, "kg")
    table = json.loads(DATA_PATH.read_text(encoding="utf-8"))

    points = {name: np.array(mark["position"], float) for name, mark in table["landmarks"].items()}
    points.update({joint["name"]: np.array(joint["position"], float) for joint in table["joints"]})
    index = {joint["name"]: i for i, joint in enumerate(table["joints"])}

    joints = []
    for joint in table["joints"]:
        position = points[joint["name"]]
        parent = joint["parent"]
        offset = position if parent is None else position - points[parent]
        segment = joint["segment"]
        if segment is None:
            segment_mass, com = 0.0, np.zeros(3)
        else:
            com_spec = segment["com"]
            start, end = points[com_spec["from"]], points[com_spec["to"]]
            segment_mass = mass * segment["mass_percent"] / 100.0
            com = start + com_spec["fraction"] * (end - start) - position
        joints.append(
            {
                "name": joint["name"],
                "parent": None if parent is None else index[parent],
                "offset": (offset * stature).tolist(),
                "rest_rotation": [0.0, 0.0, 0.0, 1.0],
                "mass_kg": segment_mass,
                "com_local": (com * stature).tolist(),
                "limit": _limit_in_radians(joint["limit"]),
                "torso": joint["torso"],
            }
        )
    return joints


def _checked(name: str, value: float, bounds: tuple[float, float], unit: str) -> float:
    """`value` as a float, or `InvalidNumberError` when it is not a finite number within `bounds`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidNumberError(name, f"must be a number, got {value!r}")
    value = float(value)
    low, high = bounds
    if not math.isfinite(value) or value <= 0.0:
        raise InvalidNumberError(name, f"must be finite and positive, got {value!r}")
    if not low <= value <= high:
        raise InvalidNumberError(
            name, f"{value:g} {unit} is outside the supported range {low:g} to {high:g} {unit}"
        )
    return value


def _limit_in_radians(spec: dict) -> dict:
    """A limit from the table (degrees) as returned by `default_joints` (radians).

    Axes are normalised and a cone's reference is made exactly perpendicular to its axis,
    removing the rounding of the six-decimal vectors in the table.
    """
    kind = spec["type"]
    if kind in ("free", "fixed"):
        return {"type": kind}
    axis = _unit(spec["axis"])
    if kind == "hinge":
        return {"type": "hinge", "axis": axis.tolist(), "range": _radians(spec["range_deg"])}
    if kind == "ball":
        ref = np.asarray(spec["ref"], float)
        return {
            "type": "ball",
            "axis": axis.tolist(),
            "ref": _unit(ref - axis * (ref @ axis)).tolist(),
            "swing": _radians(spec["swing_deg"]),
            "twist": _radians(spec["twist_deg"]),
        }
    raise ValueError(f"unknown joint limit type {kind!r} in {DATA_PATH.name}")


def _unit(vector: list[float] | np.ndarray) -> np.ndarray:
    array = np.asarray(vector, float)
    return array / np.linalg.norm(array)


def _radians(degrees: list[float]) -> list[float]:
    return [math.radians(d) for d in degrees]
