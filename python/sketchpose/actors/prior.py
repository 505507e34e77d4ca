"""The pose prior learned from motion capture (``docs/algorithms.md``, "Pose prior").

``pose_prior.json`` beside this module holds, for arms and for legs, a Gaussian mixture
over a limb's two bone directions read in the torso's frame (:func:`limb_features`, the
same definition as the core's ``LimbPrior::features``), with its provenance: the clips
it was fitted on, those held out, and the command (``scripts/fit_pose_prior.py``).

An actor whose roles name the limbs and the torso gets one prior per limb
(:func:`limb_priors`), which the core scores as the plausibility's ``prior_j``.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "LIMBS",
    "PRIOR_PATH",
    "limb_features",
    "limb_priors",
    "load_mixtures",
    "prior_clips",
    "role_joints",
]

PRIOR_PATH = Path(__file__).with_name("pose_prior.json")
"""The fitted mixtures and their provenance."""

LIMBS = {"arm": ("shoulder", "elbow", "wrist"), "leg": ("hip", "knee", "ankle")}
"""Each kind of limb's root, middle and end role (without the side)."""

_FRAME_TOP = {"arm": "shoulder", "leg": "hip"}
"""The sided role whose left-right line is the frame's x for that kind of limb."""


def _frame_roles(kind: str) -> tuple[str, str, str, str]:
    top = _FRAME_TOP[kind]
    return (f"l_{top}", f"r_{top}", "pelvis", "chest")


def limb_features(positions: np.ndarray, joint_of: Mapping[str, int]) -> dict[tuple[str, str], np.ndarray]:
    """``(kind, side) -> 6 features`` of every limb whose roles ``joint_of`` (role -> row
    of ``positions``) names: the unit directions root -> middle and middle -> end in the
    torso's frame (x from the right shoulder or hip to the left one, y from the pelvis to
    the chest made perpendicular to x, z = x cross y, forward), x negated on the right side."""
    out: dict[tuple[str, str], np.ndarray] = {}
    for kind, parts in LIMBS.items():
        roles = _frame_roles(kind)
        for side in "lr":
            needed = [*roles, *(f"{side}_{p}" for p in parts)]
            if any(r not in joint_of for r in needed):
                continue
            left, right, low, high, a, b, c = (positions[joint_of[r]] for r in needed)
            x = (left - right) / np.linalg.norm(left - right)
            y = (high - low) - x * float(x @ (high - low))
            y /= np.linalg.norm(y)
            torso_from_world = np.array([x, y, np.cross(x, y)])
            d1, d2 = torso_from_world @ (b - a), torso_from_world @ (c - b)
            f = np.concatenate([d1 / np.linalg.norm(d1), d2 / np.linalg.norm(d2)])
            if side == "r":
                f[[0, 3]] *= -1.0
            out[(kind, side)] = f
    return out


@functools.cache
def load_mixtures(path: Path = PRIOR_PATH) -> dict[str, list[dict[str, Any]]]:
    """``kind -> components`` as the core takes them (``log_peak``, ``mean``,
    ``precision_factor`` with ``Σ⁻¹ = Uᵀ U``), from the file's weights, means and
    covariances."""
    data = json.loads(path.read_text(encoding="utf-8"))
    out: dict[str, list[dict[str, Any]]] = {}
    for kind, mixture in data["mixtures"].items():
        components = []
        for w, mean, cov in zip(mixture["weights"], mixture["means"], mixture["covariances"], strict=True):
            cov = np.asarray(cov, dtype=np.float64)
            d = len(mean)
            _, log_det = np.linalg.slogdet(cov)
            # Σ⁻¹ = L Lᵀ (Cholesky), so U = Lᵀ.
            u = np.linalg.cholesky(np.linalg.inv(cov)).T
            log_peak = math.log(w) - 0.5 * d * math.log(2 * math.pi) - 0.5 * log_det
            components.append({"log_peak": log_peak, "mean": list(mean), "precision_factor": u.tolist()})
        out[kind] = components
    return out


def prior_clips(path: Path = PRIOR_PATH) -> set[str]:
    """The names (file stems) of the clips the prior was fitted on."""
    provenance = json.loads(path.read_text(encoding="utf-8"))["provenance"]
    return {Path(c).stem for c in provenance["train_clips"]}


def role_joints(names: Sequence[str], roles: Mapping[str, str]) -> dict[str, int]:
    """Role -> the index in ``names`` of a joint that ``roles`` (joint name -> role) gives
    it, the first listed where several share it; roles of joints not in ``names`` are
    left out."""
    index = {n: i for i, n in enumerate(names)}
    out: dict[str, int] = {}
    for name, role in roles.items():
        if name in index:
            out.setdefault(role, index[name])
    return out


def limb_priors(names: Sequence[str], roles: Mapping[str, str]) -> list[dict[str, Any]]:
    """The core's limb priors for an actor whose joints are ``names`` and whose joint ->
    role map is ``roles``: one per limb whose roles and torso frame are all present (none
    when the actor has no roles, a rig whose body was not recognised)."""
    joint_of = role_joints(names, roles)
    mixtures = load_mixtures() if joint_of else {}
    out: list[dict[str, Any]] = []
    for kind, parts in LIMBS.items():
        frame = _frame_roles(kind)
        for side in "lr":
            limb = [f"{side}_{p}" for p in parts]
            if all(r in joint_of for r in (*frame, *limb)):
                out.append(
                    {
                        "joints": [joint_of[r] for r in limb],
                        "frame": [joint_of[r] for r in frame],
                        "mirrored": side == "r",
                        "components": mixtures[kind],
                    }
                )
    return out
