"""Depth-sign hysteresis: a limb segment close to the image plane keeps the depth sign
it had when it last pointed clearly towards or away from the camera.

Near the image plane a segment's depth sign is what the marks say least about: a couple
of pixels of noise, or the smoothing of the rotations above it, turn it from just in
front of the plane to just behind, and back, frame after frame (most of the flips left
after the dynamic programme were of such segments, ``docs/performance.md``). Here, for
each limb segment from the limb's root outwards, a frame where the segment is within
``band_deg`` of the plane and its sign differs from the held one has the segment's depth
mirrored: the segment's joint turns it onto its mirror image through the image plane,
and the next joint turns back by as much, so that the limb below keeps its world
orientation and only moves in depth. Under weak perspective no mark moves; a mirror that
a joint's limits do not admit is left undone.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from .. import _native
from ..actor import Actor
from .viterbi import viterbi

__all__ = ["hold_depth_signs"]

FloatArray = npt.NDArray[np.float64]


def _to_mirror(r: FloatArray, band: float, flip: float, fixed: FloatArray) -> list[int]:
    """The frames to mirror, of a segment whose out-of-plane sine per frame is ``r``: the
    sign sequence (dynamic programme) that changes sign the least, a change costing
    ``flip`` and a frame whose sign is turned ``|r| / band`` (inside ``band`` only, and
    not where ``fixed``)."""
    sign = np.where(r < 0, -1.0, 1.0)
    turn = np.where((np.abs(r) < band) & ~fixed, np.abs(r) / band, np.inf)
    unary = np.stack([np.where(sign > 0, 0.0, turn), np.where(sign < 0, 0.0, turn)], axis=1)
    pairwise = np.broadcast_to(np.array([[0.0, flip], [flip, 0.0]]), (len(r) - 1, 2, 2))
    path, _ = viterbi(unary, pairwise)
    held = np.where(np.array(path) == 0, 1.0, -1.0)
    return [int(t) for t in np.flatnonzero(held != sign)]


MISS_M = 0.01
"""A mirror is kept only where the limb's joints reach the mirrored places to within this
(metres): farther, the limits stand in the way, and the marks would move."""


def _mirror(
    actor: Actor, local: FloatArray, root: FloatArray, chain: Sequence[int], k: int
) -> FloatArray | None:
    """``local`` with segment ``k`` of ``chain`` (from ``chain[k]`` to ``chain[k + 1]``)
    mirrored in depth through the plane at ``chain[k]``, every chain point kept where the
    picture shows it, the chain's joints posed so within their limits (least squares over
    a turn of each); None where they miss by more than ``MISS_M``."""
    positions, _ = actor.forward(local, None, root)
    points = positions[list(chain)]
    goal = points.copy()
    goal[k + 1, 2] -= 2.0 * (points[k + 1, 2] - points[k, 2])
    # every point keeps its place in the picture; below the mirrored one, its depth is free
    # (the next segment's sign is held in its own turn)
    kept = np.ones(goal.shape, dtype=bool)
    kept[k + 2 :, 2] = False
    joints = list(chain[:-1])

    def posed(x: FloatArray) -> FloatArray:
        out = local.copy()
        turns = Rotation.from_rotvec(x.reshape(-1, 3))
        out[joints] = (turns * Rotation.from_quat(local[joints])).as_quat()
        return np.asarray(_native.project_limits(actor.skeleton, out), dtype=np.float64)

    def miss(x: FloatArray) -> FloatArray:
        return np.asarray((actor.forward(posed(x), None, root)[0][list(chain)] - goal)[kept])

    fit = least_squares(miss, np.zeros(3 * len(joints)), xtol=1e-10, ftol=1e-10, max_nfev=200)
    out = posed(fit.x)
    reached = actor.forward(out, None, root)[0][list(chain)]
    return out if np.abs((reached - goal)[kept]).max() <= MISS_M else None


def hold_depth_signs(
    actor: Actor,
    local: FloatArray,
    root: FloatArray,
    chains: Sequence[Sequence[int]],
    band_deg: float,
    flip: float,
) -> tuple[FloatArray, int]:
    """The poses ``local`` ``(frames, joints, 4)`` (placed at ``root`` ``(frames, 3)``)
    with each segment of each chain (joints from a limb's root to its end, root first)
    mirrored in depth in each run of at most ``longest`` frames within ``band_deg`` of
    the image plane whose depth sign is the other than on both sides of it; and how many
    segment-frames were mirrored."""
    out = np.array(local, dtype=np.float64)
    if band_deg <= 0 or flip <= 0 or len(out) < 2:
        return out, 0
    band = math.sin(math.radians(band_deg))
    identity = np.tile([0.0, 0.0, 0.0, 1.0], (len(out), 1))
    mirrored = 0
    for chain in chains:
        for k, (a, b) in enumerate(itertools.pairwise(chain)):
            positions = actor.skeleton.forward_positions(out, identity, root)
            seg = positions[:, b] - positions[:, a]
            r = seg[:, 2] / np.maximum(np.linalg.norm(seg, axis=-1), 1e-12)
            # A frame whose mirror fails keeps its sign: the programme runs again without it.
            fixed = np.zeros(len(r), dtype=bool)
            mirrors: dict[int, FloatArray] = {}
            while True:
                frames = _to_mirror(r, band, flip, fixed)
                failed = False
                for t in frames:
                    if t not in mirrors:
                        pose = _mirror(actor, out[t], root[t], chain, k)
                        if pose is None:
                            fixed[t] = failed = True
                            continue
                        mirrors[t] = pose
                if not failed:
                    break
            for t in frames:
                out[t] = mirrors[t]
            mirrored += len(frames)
    return out, mirrored
