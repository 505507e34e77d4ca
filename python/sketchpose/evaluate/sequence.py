"""Temporal against frame-by-frame posing on motion-capture clips (``sketchpose eval
mocap --sequence``): marks files made from the clips, the truth to score a posed sequence
by, and the run over clips.

A clip's frames are posed on the clip's own skeleton (as ``sketchpose eval mocap`` does),
turned by one fixed view (a camera that does not move: the figure moves in the picture),
projected by weak perspective into a 1000 x 1000 image with the whole clip filling 80 %
of it, and Gaussian noise is added to every mark. The projection and the mark sets are
``sketchpose.evaluate.mocap``'s, imported.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from ..actor import Actor
from ..errors import InputError
from ..rigs import frame_placement
from ..sequence import SequenceOptions, parse_marks, solve_sequence
from ..sequence.temporal import frame_by_frame
from . import mocap
from .metrics import pa_mpjpe

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "CONTACT_M",
    "FEET",
    "TUNING_CLIPS",
    "ClipMarks",
    "ClipScore",
    "Scores",
    "clip_marks",
    "overall",
    "run_sequences",
    "score",
    "sequence_table",
    "write_marks",
]


@dataclass
class ClipMarks:
    lines: list[dict[str, Any]]
    truth: FloatArray
    """(frames, joints, 3): every actor joint in the camera's frame (metres)"""
    actor: Actor
    evaluated: list[int]
    """actor indices of the joints scored (Human3.6M's 17, as the evaluation scores)"""
    segments: list[tuple[int, int]]
    """the limb segments (upper arm, forearm, thigh, shin) whose depth flips are counted"""
    ankles: list[int]
    """actor indices of the ankles, whose sliding on the truth's contact frames is scored"""


def clip_marks(
    path: Path,
    frames: int | None = None,
    noise_px: float = 2.0,
    seed: int = 0,
    marks: str = "torso+ends+via",
    yaw_deg: float = 30.0,
    keyframe_every: int = 1,
    fps: float | None = 30.0,
) -> ClipMarks:
    """The marks file's lines (JSON data) of a clip's first ``frames`` frames, taken at
    ``fps`` (every k-th of the clip's frames, k the nearest whole ratio of the rates; None:
    every frame); with ``keyframe_every`` k > 1 only every k-th frame (and the last) is
    marked, the others ``{}``."""
    actor = Actor.load(path)
    binding = actor.binding
    assert binding is not None
    bvh = binding.rig.source
    roles = mocap._role_names(actor)
    index = {n: i for i, n in enumerate(actor.names)}
    rest = actor.rest_positions()
    orient, targets = mocap._marks(roles, marks, {j: rest[index[j]] for j in roles.values()})
    start = 1 if binding.rig.extra.get("rest") == "frame 0" else 0
    step = 1 if fps is None else max(1, round(1.0 / (bvh.frame_time * fps)))
    available = len(range(start, len(bvh.motion), step))
    count = available if frames is None else min(frames, available)
    truth = []
    for k in range(start, start + step * count, step):
        local, shift = frame_placement(binding, *bvh.frame(k))
        truth.append(actor.forward(local, None, shift)[0])
    world = np.array(truth)
    view = Rotation.from_euler("YX", [yaw_deg, 5.0], degrees=True)
    world = view.apply((world - world.reshape(-1, 3).mean(axis=0)).reshape(-1, 3)).reshape(world.shape)
    extent = float(np.ptp(world.reshape(-1, 3)[:, :2], axis=0).max())
    scale = mocap._FILL * mocap._IMAGE_PX / extent
    rng = np.random.default_rng(seed)
    lines: list[dict[str, Any]] = []
    for t in range(count):
        pixels = mocap._project(world[t] * scale, "weak-perspective")
        seen = np.clip(pixels + noise_px * rng.standard_normal(pixels.shape), 0.0, float(mocap._IMAGE_PX))
        if keyframe_every > 1 and t % keyframe_every and t != count - 1:
            lines.append({})
            continue

        def xy(j: str) -> list[float]:
            return seen[index[j]].tolist()  # noqa: B023

        body: dict[str, Any] = {
            "orient": [{"joint": j, "xy": xy(j)} for j in orient],
            "targets": [
                {"joint": j, "xy": xy(j), "via": [{"joint": v, "xy": xy(v)} for v in via]}
                for j, via in targets
            ],
        }
        if not lines:
            body = {
                "version": 1,
                "actor": str(path),
                "image": {"width": mocap._IMAGE_PX, "height": mocap._IMAGE_PX},
                "camera": {"model": "weak-perspective"},
                **body,
                "solutions": 4,
            }
        lines.append(body)
    evaluated = sorted(index[roles[r]] for r in mocap._EVALUATED if r in roles)
    segments = [(index[roles[a]], index[roles[b]]) for a, b in mocap._SEGMENTS if a in roles and b in roles]
    ankles = [index[roles[r]] for r in ("l_ankle", "r_ankle") if r in roles]
    return ClipMarks(lines, world, actor, evaluated, segments, ankles)


def write_marks(lines: list[dict[str, Any]], path: Path) -> Path:
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return path


@dataclass
class Scores:
    pa_mpjpe_mm: float
    accel_error_mm: float
    """mean over frames and joints of the difference of second differences (mm/frame^2),
    pelvis-centred as VIBE computes it"""
    flip_rate: float
    """segment depth signs that change between consecutive frames while the truth's do not,
    over the segment-frame pairs counted (segments out of the image plane by more than the
    evaluation's ``FLIP_MIN_DEG`` in both frames of the truth)"""
    foot_skate_mm: float
    """the ankles' mean movement (mm/frame, in the camera's frame) between consecutive
    frames where the truth's ankle moves less than ``CONTACT_M``: a planted foot's sliding"""
    truth_skate_mm: float
    """the truth's own on those frames"""


CONTACT_M = 0.01
"""An ankle of the truth moving less than this between frames (30 cm/s at 30 fps) is on
the ground."""


def _skate(positions: FloatArray, clip: ClipMarks) -> tuple[float, float]:
    """(ours, the truth's) mean ankle movement over the truth's contact frame pairs (mm)."""
    ours, truth = [], []
    for a in clip.ankles:
        step_t = np.linalg.norm(np.diff(clip.truth[:, a], axis=0), axis=-1)
        on = step_t < CONTACT_M
        ours.extend(np.linalg.norm(np.diff(positions[:, a], axis=0), axis=-1)[on])
        truth.extend(step_t[on])
    if not ours:
        return math.nan, math.nan
    return 1000 * float(np.mean(ours)), 1000 * float(np.mean(truth))


def score(positions: FloatArray, clip: ClipMarks) -> Scores:
    """``positions`` (frames, joints, 3) against the clip's truth."""
    ev = clip.evaluated
    pa = float(np.mean([pa_mpjpe(p[ev], t[ev]) for p, t in zip(positions, clip.truth, strict=True)]))
    centred = positions[:, ev] - positions[:, [0]]
    truth = clip.truth[:, ev] - clip.truth[:, [0]]
    accel = lambda x: x[2:] - 2 * x[1:-1] + x[:-2]  # noqa: E731
    acc = float(np.linalg.norm(accel(centred) - accel(truth), axis=-1).mean()) if len(positions) > 2 else 0.0
    sin_min = math.sin(math.radians(mocap.FLIP_MIN_DEG))
    flips = counted = 0
    for a, b in clip.segments:
        dz_t = clip.truth[:, b, 2] - clip.truth[:, a, 2]
        length = np.linalg.norm(clip.truth[:, b] - clip.truth[:, a], axis=-1)
        out = np.abs(dz_t) >= sin_min * length
        dz = positions[:, b, 2] - positions[:, a, 2]
        ok = out[1:] & out[:-1] & (np.sign(dz_t[1:]) == np.sign(dz_t[:-1]))
        counted += int(ok.sum())
        flips += int((ok & (np.sign(dz[1:]) != np.sign(dz[:-1]))).sum())
    return Scores(1000 * pa, 1000 * acc, flips / counted if counted else 0.0, *_skate(positions, clip))


@dataclass
class ClipScore:
    clip: str
    frames: int
    per_frame: Scores
    temporal: Scores
    seconds: dict[str, float]
    """solve time of each mode"""
    feet: Scores | None = None
    """temporal with the feet planted (``SequenceOptions.foot_contact``), where it was on"""

    def modes(self) -> list[tuple[str, Scores]]:
        rows = [("per-frame", self.per_frame), ("temporal", self.temporal)]
        return rows + ([] if self.feet is None else [(FEET, self.feet)])


FEET = "temporal+feet"
"""The mode name of temporal posing with foot contact."""


def run_sequences(
    clips: list[Path],
    frames: int | None = 300,
    noise_px: float = 2.0,
    seed: int = 0,
    options: SequenceOptions | None = None,
    progress: Callable[[str], None] = lambda line: None,
) -> list[ClipScore]:
    """Each clip's first ``frames`` frames at 30 fps, posed frame by frame and temporally."""
    options = options or SequenceOptions()
    out = []
    for path in clips:
        try:
            clip = clip_marks(path, frames, noise_px, seed)
        except InputError as e:
            progress(f"{path.stem}: skipped: {e}")
            continue
        marked = parse_marks([json.dumps(line) for line in clip.lines])
        scores, seconds = [], {}
        modes = [("per-frame", frame_by_frame(options)), ("temporal", replace(options, foot_contact=None))]
        if options.foot_contact is not None:
            modes.append((FEET, options))
        for mode, opts in modes:
            began = time.perf_counter()
            seq = solve_sequence(clip.actor, marked, opts)
            seconds[mode] = time.perf_counter() - began
            scores.append(score(np.array([f.positions for f in seq.frames]), clip))
        out.append(ClipScore(path.stem, len(marked), scores[0], scores[1], seconds, *scores[2:]))
        progress(f"{path.stem}: {len(marked)} frames")
    return out


def overall(rows: list[ClipScore], mode: str) -> Scores:
    """Frame-weighted means over clips (flip rate: weighted by frames too)."""
    got = [(r.frames, dict(r.modes())[mode]) for r in rows]
    n = sum(k for k, _ in got)
    skating = [(k, s) for k, s in got if not math.isnan(s.foot_skate_mm)]
    m = sum(k for k, _ in skating)
    return Scores(
        sum(k * s.pa_mpjpe_mm for k, s in got) / n,
        sum(k * s.accel_error_mm for k, s in got) / n,
        sum(k * s.flip_rate for k, s in got) / n,
        sum(k * s.foot_skate_mm for k, s in skating) / m if m else math.nan,
        sum(k * s.truth_skate_mm for k, s in skating) / m if m else math.nan,
    )


TUNING_CLIPS = ("cmu_jumping_jacks_excerpt_30fps", "12_03_walk")
"""The clips the default weights and cut-offs were chosen on; the others are held out."""


def sequence_table(rows: list[ClipScore]) -> str:
    """The per-clip and overall table (markdown): all clips, then the held-out ones."""
    lines = [
        "| clip | frames | mode | PA-MPJPE (mm) | accel (mm/frame²) | flip rate | foot skate, ours / truth "
        "(mm/frame) | frames/s |",
        "|---|---:|---|---:|---:|---:|---:|---:|",
    ]
    row = lambda s: (  # noqa: E731
        f"{s.pa_mpjpe_mm:.1f} | {s.accel_error_mm:.2f} | {100 * s.flip_rate:.2f} % | "
        f"{s.foot_skate_mm:.1f} / {s.truth_skate_mm:.1f}"
    )
    for r in rows:
        for mode, s in r.modes():
            lines.append(f"| {r.clip} | {r.frames} | {mode} | {row(s)} | {r.frames / r.seconds[mode]:.0f} |")
    tuning = [r for r in rows if r.clip in TUNING_CLIPS]
    held_out = [r for r in rows if r.clip not in TUNING_CLIPS]
    for name, group in (("**all**", rows), ("**tuning**", tuning), ("**held out**", held_out)):
        if not group:
            continue
        n = sum(r.frames for r in group)
        for mode, _ in group[0].modes():
            lines.append(f"| {name} | {n} | {mode} | {row(overall(group, mode))} | |")
    return "\n".join(lines) + "\n"
