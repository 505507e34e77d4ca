"""A sequence of marked frames posed as one coherent, smooth motion.

1. Frames whose left and right labels are swapped (a detector's slip) are renamed
   (``swap.py``, ``SequenceOptions.unswap``); the marks are smoothed over time (One-Euro,
   ``SequenceOptions.marks``).
2. Every frame is solved on its own in each view the marks allow (the chosen orientation
   and its depth mirror, ``views``), each giving its ranked full-body solutions. The core
   takes no start pose, so there is no warm start: the frames are independent, and are
   solved in chunks by the core on ``workers`` threads without the GIL, each frame's
   orientation found once for both views (``api.pose_frames``).
3. One candidate per frame is chosen over the whole sequence by dynamic programming
   (``viterbi``), minimising, for each frame, ``Weights`` (see ``docs/algorithms.md``):
   ``fit * (orientation residual + solution error, px) + work * work_j + rank * (rank - 1)
   + view * [mirrored]``, plus between consecutive frames ``motion * sum over joints of the
   change of their root-relative positions (cm)``.
4. The chosen poses' rotations (sign-aligned quaternions, ``rotations``) and the root's
   position (``root``) are smoothed, the rotations put back inside the joint limits.
5. The root moves: under perspective it is where the solve put it; under weak perspective
   its depth follows the image scale, ``z = z_solved + depth_m * (1 - s_ref / s)`` with
   ``s_ref`` the sequence's median pixels per metre (a figure half as large is twice as far
   from a camera ``depth_m`` away).
6. Optionally (``foot_contact``) each foot whose mark stays put is planted: the leg
   re-posed by a two-bone IK over the interval (``contact.py``), the pelvis unchanged.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _native
from ..actor import Actor
from ..api import pose_frames
from ..errors import InputError
from ..request import PoseRequest
from ..result import Limb, LimbSolution, PoseResult, Solution
from .contact import Contact, FootContact, legs_of, plant_feet
from .depth import hold_depth_signs
from .filters import OneEuro, one_euro, smooth_quaternions
from .marks import Key, MarkedFrames, mark_tracks, marks_of
from .swap import unswap
from .viterbi import viterbi

__all__ = ["FrameResult", "SequenceOptions", "SequenceResult", "Weights", "solve_sequence"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Weights:
    """The costs the dynamic programme adds up (``docs/algorithms.md``, "Sequences")."""

    fit: float = 1.0
    """per pixel of the orientation's residual plus the solution's error"""
    work: float = 0.1
    """per joule of the solution's physical work"""
    rank: float = 5.0
    """per place below the view's first solution"""
    view: float = 5.0
    """for a view other than the one the core chooses (the depth mirror)"""
    motion: float = 0.5
    """per centimetre of joint movement between frames (summed over the joints, each
    relative to the root)"""
    flip: float = 20.0
    """per limb segment whose depth sign changes between frames, where the segment is
    out of the image plane by more than ``FLIP_MIN_SIN`` in both"""


@dataclass(frozen=True)
class SequenceOptions:
    fps: float = 30.0
    weights: Weights = field(default_factory=Weights)
    marks: OneEuro = field(
        default_factory=lambda: OneEuro(min_cutoff=2.0, beta=0.02, d_cutoff=1.0, two_way=True)
    )
    """smoothing of the marks (pixels)"""
    rotations: OneEuro = field(
        default_factory=lambda: OneEuro(min_cutoff=2.0, beta=0.5, d_cutoff=1.0, two_way=True)
    )
    """smoothing of the joint rotations (quaternion components)"""
    root: OneEuro = field(
        default_factory=lambda: OneEuro(min_cutoff=2.0, beta=0.5, d_cutoff=1.0, two_way=True)
    )
    """smoothing of the root's position (metres)"""
    views: int = 2
    """views solved per frame: 1 the core's choice only, 2 with its depth mirror"""
    temporal: bool = True
    """False: frame by frame (each frame's first solution in the core's view, nothing
    smoothed), the baseline the temporal solve is measured against"""
    depth_band_deg: float = 0.0
    """depth-sign hold (``depth.py``): a limb segment within this angle of the image plane
    may be mirrored in depth so that its sign changes less often; 0: off. 30 with
    ``depth_flip`` 3 was chosen on ``TUNING_CLIPS`` (docs/performance.md); off by default,
    as its least-squares mirrors cost about 20 ms a frame"""
    depth_flip: float = 3.0
    """the depth-sign hold's cost of a sign change, against a frame mirrored
    (``|sin| / sin(depth_band_deg)``)"""
    depth_m: float = 4.0
    """weak perspective: the camera's distance at the median scale"""
    unswap: bool = True
    """rename the marks of frames whose left and right labels are swapped (``swap.py``)"""
    workers: int = 2
    """solver threads (the core runs a chunk of frames without the GIL)"""
    foot_contact: FootContact | None = None
    """feet planted where their marks stay put (``contact.py``); None: off"""


@dataclass(slots=True)
class FrameResult:
    """A frame's outcome: ``request`` the frame's marks as given (or interpolated),
    ``result`` the solve of its smoothed marks in the chosen ``view``, ``limbs`` each
    target's chosen limb solution (rank, from 1) in it and ``scores`` the full-body
    solution's that they make; ``local_rotations`` (the root's in the world),
    ``world_rotations`` and ``positions`` are the final, smoothed pose."""

    frame: int
    interpolated: bool
    request: PoseRequest
    view: int
    limbs: dict[str, int]
    scores: dict[str, Any]
    result: PoseResult
    local_rotations: FloatArray
    world_rotations: FloatArray
    positions: FloatArray
    swapped: bool = False
    """its marks' left and right labels were swapped, and are renamed in ``request``"""


@dataclass
class SequenceResult:
    actor: Actor
    options: SequenceOptions
    frames: list[FrameResult]
    cost: float
    seconds: dict[str, float]
    raw_local_rotations: FloatArray
    """(frames, joints, 4): the chosen poses' rotations before smoothing (the root's in
    the world)"""
    mark_keys: list[Key]
    marks: FloatArray
    """(frames, len(mark_keys), 2): the marks posed (smoothed), NaN where a frame has none"""
    contacts: list[Contact] = field(default_factory=list)
    """the feet planted (``SequenceOptions.foot_contact``)"""
    contact_px: tuple[float, float] = (math.nan, math.nan)
    """the legs' marks' (knees, ankles) mean reprojection error over the frames the
    planting moved, before and after it (px)"""


def _smoothed_marks(
    marked: MarkedFrames, options: SequenceOptions
) -> tuple[list[Key], FloatArray, list[list[tuple[float, float]]]]:
    """Every mark's place over the frames, each One-Euro filtered over the frames that
    have it: the marks' keys, their pixels ``(frames, keys, 2)`` (NaN where a frame has
    none) and each frame's pixels in its request's order (``api.native_request``)."""
    tracks = mark_tracks([marks_of(r) for r in marked.requests])
    keys, xy = tracks.columns, tracks.xy
    if options.temporal and not options.marks.passes and len(marked) >= 2:
        # The filter's output is a weighted mean of the frame's marks over time, each
        # weight in [0, 1] summing to 1, so every mark stays inside the image that the
        # marks were checked against.
        xy = one_euro(xy, options.fps, options.marks)
    rows: list[list[tuple[float, float]]] = [[] for _ in marked.requests]
    for layout, frames in tracks.layouts.items():  # marks_of lists them in native_request's order
        for t, row in zip(frames, xy[np.ix_(frames, [keys[k] for k in layout])].tolist(), strict=True):
            rows[t] = row
    return list(keys), xy, rows


def _solve_frames(
    actor: Actor,
    requests: list[PoseRequest],
    marks: list[list[tuple[float, float]]],
    views: int,
    options: SequenceOptions,
    progress: Callable[[int, int], None],
) -> list[list[PoseResult]]:
    """Every frame solved in its first ``views`` views, in chunks (for the progress)."""
    solved: list[list[PoseResult]] = []
    chunk = 512
    for lo in range(0, len(requests), chunk):
        hi = min(lo + chunk, len(requests))
        try:
            solved.extend(
                pose_frames(actor, requests[lo:hi], marks[lo:hi], views=views, workers=options.workers)
            )
        except InputError:
            for k in range(lo, hi):  # the frame that failed, named
                try:
                    pose_frames(actor, [requests[k]], [marks[k]], views=views)
                except InputError as e:
                    raise InputError(f"line {k + 1} (frame {k}): {e.field}", e.problem) from None
            raise
        progress(hi, len(requests))
    return solved


def _root_depth(root: FloatArray, results: list[PoseResult], options: SequenceOptions) -> FloatArray:
    """Weak perspective: the root's depth from the image scale (the module's step 5)."""
    scales = [r.orientation.scale_px_per_m for r in results]
    if not all(s is not None and s > 0 for s in scales):
        return root
    s = np.array(scales, dtype=np.float64)
    out = root.copy()
    out[:, 2] += options.depth_m * (1.0 - float(np.median(s)) / s)
    return out


def _subtree(actor: Actor, joint: int) -> list[int]:
    """``joint`` and every joint below it (parents come first)."""
    inside = {joint}
    for i, p in enumerate(actor.parents):
        if p in inside:
            inside.add(i)
    return sorted(inside)


class _Limbs:
    """Each limb's chain joints and the joints it moves, found once per actor."""

    def __init__(self, actor: Actor) -> None:
        self.actor = actor
        self._moved: dict[str, list[int]] = {}
        self._chain: dict[str, list[int]] = {}

    def chain(self, limb: Limb) -> list[int]:
        if limb.target not in self._chain:
            self._chain[limb.target] = [self.actor.index(j) for j in limb.chain[:-1]]
            self._moved[limb.target] = _subtree(self.actor, self._chain[limb.target][0])
        return self._chain[limb.target]

    def moved(self, limb: Limb) -> list[int]:
        self.chain(limb)
        return self._moved[limb.target]

    def torso(self, results: list[PoseResult]) -> list[int]:
        limbs = {j for r in results for limb in r.limbs for j in self.moved(limb)}
        return [i for i in range(len(self.actor)) if i not in limbs]


def _compose(result: PoseResult, picks: dict[str, int], limbs: _Limbs) -> FloatArray:
    """Local rotations of ``result``'s torso with each limb's picked solution (index):
    the core's full-body solutions are exactly such combinations."""
    local = np.array(result.solutions[0].local_rotations, dtype=np.float64)
    for limb in result.limbs:
        local[limbs.chain(limb)] = limb.solutions[picks[limb.target]].local_rotations
    return local


def _shapes(actor: Actor, poses: list[tuple[PoseResult, FloatArray]], joints: list[int]) -> FloatArray:
    """Root-relative positions (cm) of ``joints`` ``(poses, joints, 3)`` in each pose
    (its result's view and local rotations)."""
    if not poses:
        return np.zeros((0, len(joints), 3))
    local = np.array([p for _, p in poses], dtype=np.float64)
    rotation = np.array([r.orientation.rotation for r, _ in poses], dtype=np.float64)
    translation = np.array([r.orientation.translation for r, _ in poses], dtype=np.float64)
    positions = actor.skeleton.forward_positions(local, rotation, translation)
    return np.asarray(100.0 * (positions[:, joints] - positions[:, [0]]), dtype=np.float64)


def _padded(rows: list[FloatArray], fill: float) -> FloatArray:
    """Rows of differing lengths ``(n_t, ...)`` as one array ``(frames, max n_t, ...)``."""
    k = max(len(r) for r in rows)
    out = np.full((len(rows), k, *rows[0].shape[1:]), fill)
    for t, r in enumerate(rows):
        out[t, : len(r)] = r
    return out


FLIP_MIN_SIN = math.sin(math.radians(10.0))
"""A segment counts as pointing towards or away from the camera beyond this (the
evaluation's ``FLIP_MIN_DEG``)."""


def _depth_signs(shape: FloatArray, points: list[int]) -> FloatArray:
    """``(..., segments)``: +1 or -1 where a chain segment (between consecutive ``points``
    of ``shape`` ``(..., joints, 3)``) points out of the image plane beyond
    ``FLIP_MIN_SIN``, else 0."""
    seg = shape[..., points[1:], :] - shape[..., points[:-1], :]
    length = np.linalg.norm(seg, axis=-1)
    dz = seg[..., 2]
    return np.where(np.abs(dz) > FLIP_MIN_SIN * np.maximum(length, 1e-12), np.sign(dz), 0.0)


def _flips(w: Weights, signs: FloatArray) -> FloatArray:
    """``(frames - 1, n, n)``: the flip cost between consecutive frames' candidates, of
    their depth signs ``(frames, n, segments)``."""
    if w.flip == 0:
        return np.zeros((len(signs) - 1, signs.shape[1], signs.shape[1]))
    flipped = (signs[:-1, :, None] * signs[1:, None, :]) < 0
    return np.asarray(w.flip * flipped.sum(axis=-1), dtype=np.float64)


def _motion(w: Weights, shapes: FloatArray) -> FloatArray:
    """``(frames - 1, n, n)``: the change cost between consecutive frames' candidates, of
    their shapes ``(frames, n, joints, 3)``."""
    d = np.linalg.norm(shapes[:-1, :, None] - shapes[1:, None, :], axis=-1)
    return np.asarray(w.motion * d.sum(axis=-1), dtype=np.float64)


def _body_cost(w: Weights, s: LimbSolution | Solution) -> float:
    return w.fit * s.error_px + w.work * s.work_j + w.rank * (s.rank - 1)


def _limb_costs(w: Weights, limb: Limb, core: int) -> FloatArray:
    """Each of a limb's solutions' frame cost: its work, the pixels it fits worse than the
    core's pick (the limb's solution in the first full-body solution; fitting better is
    not rewarded, as the core's choice weighs fit against work over the whole body), and
    ``rank`` for not being the core's pick. With no motion cost the core's pick wins."""
    e0 = limb.solutions[core].error_px
    return np.array(
        [
            w.work * s.work_j + w.fit * max(0.0, s.error_px - e0) + w.rank * (k != core)
            for k, s in enumerate(limb.solutions)
        ]
    )


def _choose_views(
    solved: list[list[PoseResult]], actor: Actor, limbs: _Limbs, w: Weights
) -> tuple[list[int], float]:
    """The view of every frame: its fit and best full-body solution, and the torso's motion."""
    torso = limbs.torso([r for views in solved for r in views[:1]])
    unary = _padded(
        [
            np.array(
                [
                    w.fit * r.orientation.residual_px
                    + w.view * (v > 0)
                    + min(_body_cost(w, s) for s in r.solutions)
                    for v, r in enumerate(views)
                ]
            )
            for views in solved
        ],
        math.inf,
    )
    flat = _shapes(
        actor, [(r, np.asarray(r.solutions[0].local_rotations)) for views in solved for r in views], torso
    )
    counts = np.cumsum([0, *(len(views) for views in solved)])
    shapes = _padded([flat[a:b] for a, b in itertools.pairwise(counts)], 0.0)
    return viterbi(unary, _motion(w, shapes))


def _choose_limbs(
    results: list[PoseResult], actor: Actor, limbs: _Limbs, w: Weights
) -> tuple[list[dict[str, int]], float]:
    """Every limb's solution in every frame, given the frames' views: the torso does not
    depend on the limbs' choices and the limbs not on each other's, so each limb's
    sequence is a programme of its own. A frame without the limb has one choice, costing
    nothing, and no change cost to or from it."""
    targets = list(dict.fromkeys(limb.target for r in results for limb in r.limbs))
    picks: list[dict[str, int]] = [{} for _ in results]
    total = 0.0
    for target in targets:
        found = [next((limb for limb in r.limbs if limb.target == target), None) for r in results]
        some = next(limb for limb in found if limb is not None)
        chain, moved = limbs.chain(some), limbs.moved(some)
        unary: list[FloatArray] = []
        poses: list[tuple[PoseResult, FloatArray]] = []
        counts = [0]
        for r, limb in zip(results, found, strict=True):
            if limb is None:
                unary.append(np.zeros(1))
                counts.append(counts[-1])
                continue
            unary.append(_limb_costs(w, limb, r.solutions[0].limbs[target] - 1))
            base = np.asarray(r.solutions[0].local_rotations, dtype=np.float64)
            for s in limb.solutions:
                local = base.copy()
                local[chain] = s.local_rotations
                poses.append((r, local))
            counts.append(counts[-1] + len(limb.solutions))
        flat = _shapes(actor, poses, moved)
        empty = np.zeros((1, len(moved), 3))
        shapes = _padded([flat[a:b] if b > a else empty for a, b in itertools.pairwise(counts)], 0.0)
        points = [moved.index(j) for j in (*chain, actor.index(target))]
        present = np.array([limb is not None for limb in found])
        both = (present[:-1] & present[1:])[:, None, None]
        pairwise = np.where(both, _motion(w, shapes) + _flips(w, _depth_signs(shapes, points)), 0.0)
        path, cost = viterbi(_padded(unary, math.inf), pairwise)
        total += cost
        for t, (limb, k) in enumerate(zip(found, path, strict=True)):
            if limb is not None:
                picks[t][target] = k
    return picks, total


def _scores(
    actor: Actor,
    result: PoseResult,
    picks: dict[str, int],
    limbs: _Limbs,
    raw: FloatArray,
    final: FloatArray,
    root: FloatArray,
) -> dict[str, Any]:
    """A full-body solution's scores (response v1's ``Scores``) from its limbs', as the
    core adds them up; the plausibility terms are the core's of the final pose ``final``,
    its limbs posed from ``raw`` (the chosen pose) with them at rest, placed at ``root``."""
    chosen = [limb.solutions[picks[limb.target]] for limb in result.limbs]
    start = raw.copy()
    for limb in result.limbs:
        chain = limbs.chain(limb)
        start[chain] = [actor.joints[j]["rest_rotation"] for j in chain]
    targets = [actor.index(limb.target) for limb in result.limbs]
    balance, intersection, comfort, prior = _native.plausibility(
        actor.skeleton, start, final, np.array([0.0, 0.0, 0.0, 1.0]), root, targets
    )
    work = float(sum(s.work_j for s in chosen))
    return {
        "rank": 1,
        "work_j": work,
        "plausibility": {
            "balance_j": balance,
            "intersection_j": intersection,
            "comfort_j": comfort,
            "prior_j": prior,
            "score_j": work + balance + intersection + comfort + prior,
        },
        "net_potential_j": float(sum(s.net_potential_j for s in chosen)),
        "error_px": float(max((s.error_px for s in chosen), default=0.0)),
        "converged": all(s.converged for s in chosen),
        "iterations": sum(s.iterations for s in chosen),
        "time_us": float(sum(s.time_us for s in chosen)),
    }


def _marks_px(
    actor: Actor,
    results: list[PoseResult],
    local: FloatArray,
    roots: FloatArray,
    marks: FloatArray,
    columns: dict[int, int],
    frames: list[int],
) -> float:
    """The mean distance (px) of the marks ``columns`` (column -> joint) from their joints
    projected by each frame's view, over ``frames``."""
    misses = []
    for t in frames:
        positions = actor.forward(local[t], None, roots[t])[0]
        for c, j in columns.items():
            if not np.isnan(marks[t, c, 0]):
                misses.append(np.linalg.norm(results[t].orientation.project(positions[[j]])[0] - marks[t, c]))
    return float(np.mean(misses)) if misses else math.nan


def solve_sequence(
    actor: Actor,
    marked: MarkedFrames,
    options: SequenceOptions | None = None,
    progress: Callable[[int, int], None] = lambda done, total: None,
) -> SequenceResult:
    """Poses every frame of ``marked`` (see the module's doc)."""
    options = options or SequenceOptions()
    if not (options.fps > 0 and math.isfinite(options.fps)):
        raise InputError("fps", f"must be a positive number, got {options.fps}")
    if options.foot_contact is not None:
        options.foot_contact.check()
    seconds: dict[str, float] = {}
    start = time.perf_counter()
    swapped = [False] * len(marked)
    if options.unswap:
        marked, swapped = unswap(actor, marked)
    requests = list(marked.requests)
    keys, smoothed, marks = _smoothed_marks(marked, options)
    seconds["marks"] = time.perf_counter() - start
    views = options.views if options.temporal else 1

    start = time.perf_counter()
    solved = _solve_frames(actor, requests, marks, views, options, progress)
    seconds["solve"] = time.perf_counter() - start

    start = time.perf_counter()
    limbs = _Limbs(actor)
    if options.temporal:
        views, cost = _choose_views(solved, actor, limbs, options.weights)
        results = [r[v] for r, v in zip(solved, views, strict=True)]
        picks, limb_cost = _choose_limbs(results, actor, limbs, options.weights)
        cost += limb_cost
    else:  # each frame's first solution in the core's view
        views, cost = [0] * len(solved), math.nan
        results = [r[0] for r in solved]
        picks = [{t: k - 1 for t, k in r.solutions[0].limbs.items()} for r in results]
    seconds["choose"] = time.perf_counter() - start

    start = time.perf_counter()
    local = np.array([_compose(r, p, limbs) for r, p in zip(results, picks, strict=True)])
    local[:, 0] = [r.solutions[0].world_rotations[0] for r in results]  # the torso is every solution's
    root = np.array([r.solutions[0].positions[0] for r in results], dtype=np.float64)
    raw = local.copy()
    if options.temporal:
        root = _root_depth(root, results, options)
        local = smooth_quaternions(local, options.fps, options.rotations)
        root = one_euro(root, options.fps, options.root)
        for t in range(len(local)):  # a smoothed rotation may leave its joint's limit
            # only where the chosen pose kept it: the core leaves some joints outside
            # (the torso's, solved as one), and projecting those would bend the body
            inside = (
                np.abs(np.abs(np.sum(_native.project_limits(actor.skeleton, raw[t]) * raw[t], axis=-1)) - 1)
                < 1e-9
            )
            inside[0] = False
            local[t, inside] = _native.project_limits(actor.skeleton, local[t])[inside]
        chains = {
            limb.target: [*limbs.chain(limb), actor.index(limb.target)] for r in results for limb in r.limbs
        }
        offset0 = np.asarray(actor.joints[0]["offset"], dtype=np.float64)
        local, _ = hold_depth_signs(
            actor, local, root - offset0, list(chains.values()), options.depth_band_deg, options.depth_flip
        )
    offset = np.asarray(actor.joints[0]["offset"], dtype=np.float64)
    contacts: list[Contact] = []
    contact_px = (math.nan, math.nan)
    if options.temporal and options.foot_contact is not None:
        legs = legs_of(actor, [k[-1] for k in keys])
        before, placed = local, root
        weak = all(r.orientation.scale_px_per_m is not None for r in results)
        local, root, contacts = plant_feet(
            actor, local, root - offset, smoothed, legs, options.foot_contact, weak
        )
        root += offset
        moved = [t for t in range(len(local)) if not np.array_equal(before[t], local[t])]
        leg_joints = {actor.names[j] for leg in legs for j in (leg.knee, leg.ankle)}
        columns = {
            c: actor.index(k[-1]) for c, k in enumerate(keys) if k[0] != "orient" and k[-1] in leg_joints
        }
        contact_px = (
            _marks_px(actor, results, before, placed - offset, smoothed, columns, moved),
            _marks_px(actor, results, local, root - offset, smoothed, columns, moved),
        )
    frames = []
    for t, (r, v, p) in enumerate(zip(results, views, picks, strict=True)):
        positions, world = actor.forward(local[t], None, root[t] - offset)
        scores = _scores(actor, r, p, limbs, raw[t], local[t], root[t] - offset)
        frames.append(
            FrameResult(
                t,
                marked.interpolated[t],
                requests[t],
                v,
                {target: k + 1 for target, k in p.items()},
                scores,
                r,
                local[t],
                world,
                positions,
                swapped[t],
            )
        )
    seconds["smooth"] = time.perf_counter() - start
    return SequenceResult(actor, options, frames, cost, seconds, raw, keys, smoothed, contacts, contact_px)


def frame_by_frame(options: SequenceOptions) -> SequenceOptions:
    """The same options, solving each frame on its own (the baseline)."""
    return replace(options, temporal=False)
