"""The marks along the matched limbs, and which side is left.

Where the arms meet the spine (``J1``) and where the legs do (``J2``) come from the match.
A shoulder is on the arm's path where it leaves the body: past the body's half-width at
``J1`` (a filled torso) and at least ``ROOT_OUT`` of the spine out (a stick figure, whose
arms leave a spine one stroke wide); a hip likewise on the leg's path from ``J2``. A hand
or a foot is the limb's end, or where its end forks (fingers, toes: other ends that leave
the limb in its last ``FORK`` of length). ``Neck``
is the shoulders' midpoint and ``Hips`` the hips' (the drawings' convention, as the bundled
demo is marked: ``python/sketchpose/data/char4``). An elbow or a knee is at the limb's
clear bend (``BEND``) when it has one, else at the actor's bone-length ratio along the path.

**Symmetry rule**: a drawing is taken as a front view, so the character's right is on the
image's left of its spine (seen with the head up). ``Marks.mirrored()`` is the other
labelling, a back view.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..marks import Mark, Marks, Target
from .graph import StrokeGraph
from .match import Match

__all__ = ["BEND", "FORK", "RATIO_CONFIDENCE", "ROOT_OUT", "place_marks"]

ROOT_OUT = 0.15
"""The least path length from the spine to a shoulder or a hip, as a share of the spine."""

FORK = 0.25
"""The share of a limb, from its end, in which other ends leaving it are its fingers or toes."""

BEND = 0.12
"""A limb bends clearly where its path strays from the straight line between its ends by
this share of that line's length, in the middle half of the limb."""

RATIO_CONFIDENCE = 0.6
"""An elbow or a knee placed by ratio (no clear bend) keeps this share of the match's confidence."""

_ROOT_CONFIDENCE = 0.8  # a shoulder or a hip is placed by a rule, not seen


class _Limb(NamedTuple):
    root: npt.NDArray[np.float64]  # shoulder or hip
    middle: npt.NDArray[np.float64]  # elbow or knee
    bend: bool  # the middle is a seen bend, not a ratio
    end: npt.NDArray[np.float64]  # hand or foot
    side: float  # how far the root lies to the image's left of the spine


def _along(g: StrokeGraph, path: npt.NDArray[np.intp], s: float) -> npt.NDArray[np.float64]:
    """The point at path length ``s`` from the path's start (clamped to its ends)."""
    p = g.xy[path]
    seg = np.hypot(*np.diff(p, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = float(np.clip(s, 0.0, cum[-1]))
    i = int(np.clip(np.searchsorted(cum, s) - 1, 0, max(len(p) - 2, 0)))
    if len(p) == 1 or seg[i] == 0:
        return p[min(i, len(p) - 1)].copy()
    t = (s - cum[i]) / seg[i]
    return p[i] + t * (p[i + 1] - p[i])


def _length(g: StrokeGraph, path: npt.NDArray[np.intp]) -> float:
    return float(np.hypot(*np.diff(g.xy[path], axis=0).T).sum()) if len(path) > 1 else 0.0


def _middle(g: StrokeGraph, path: npt.NDArray[np.intp], ratio: float) -> tuple[npt.NDArray[np.float64], bool]:
    """The limb's middle joint on ``path`` (root to end): its clear bend, else ``ratio`` of
    the path's length from the root; and whether it was a bend."""
    p = g.xy[path]
    chord = p[-1] - p[0]
    length = float(np.hypot(*chord))
    if len(p) > 2 and length > 0:
        off = np.abs(chord[0] * (p[:, 1] - p[0, 1]) - chord[1] * (p[:, 0] - p[0, 0])) / length
        cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        i = int(np.argmax(off))  # the farthest point from the chord: a bend only if in the middle half
        if off[i] >= BEND * length and 0.25 * cum[-1] <= cum[i] <= 0.75 * cum[-1]:
            return p[i].copy(), True
    return _along(g, path, ratio * _length(g, path)), False


def place_marks(
    g: StrokeGraph,
    m: Match,
    ratios: tuple[float, float],
    names: Mapping[str, str],
    size: tuple[int, int],
    scale: float = 1.0,
) -> Marks:
    """The marks of match ``m``: ``ratios`` are the actor's upper arm over its arm and its
    thigh over its leg; ``names`` the actor's joint for each default-actor name
    (``marks.joint_names``); ``size`` the image's (width, height) and ``scale`` its pixels
    per graph pixel."""
    to_hand = [g.path(m.head, a) for a in m.hands]
    to_foot = [g.path(m.head, f) for f in m.feet]

    def tail(path: npt.NDArray[np.intp], at: float) -> npt.NDArray[np.intp]:
        along = g.dist[m.head, path]
        return path[along >= at]

    j1 = (_along(g, to_hand[0], m.arms_at[0]) + _along(g, to_hand[1], m.arms_at[1])) / 2
    j2 = _along(g, to_foot[0], m.legs_at)
    spine = max(m.legs_at - min(m.arms_at), 0.0)
    up = j1 - j2 if spine > 0 else g.xy[g.ends[m.head]] - j2
    image_left = np.array([up[1], -up[0]]) / max(float(np.hypot(*up)), 1e-9)

    d = g.between()
    others = [x for x in range(len(g.ends)) if x not in (m.head, *m.hands, *m.feet)]

    def limb(path: npt.NDArray[np.intp], at: float, base: npt.NDArray[np.float64], ratio: float) -> _Limb:
        part = tail(path, at)  # from where the limb leaves the spine to its end
        if len(part) < 2:
            part = path[-2:]
        along = g.dist[m.head, part] - g.dist[m.head, part[0]]
        end = int(np.nonzero(g.ends == part[-1])[0][0])
        forks = [(d[m.head, x] + d[m.head, end] - d[x, end]) / 2 - g.dist[m.head, part[0]] for x in others]
        forks = [t for t in forks if (1 - FORK) * along[-1] <= t < along[-1]]
        if forks:  # the hand (foot) is where its fingers (toes) part
            keep = along <= min(forks)
            part, along = part[keep], along[keep]
            if len(part) < 2:
                part, along = path[-2:], g.dist[m.head, path[-2:]] - g.dist[m.head, path[-2]]
        out = min(max(float(g.width[part[0]]), ROOT_OUT * spine), 0.4 * float(along[-1]))
        root = _along(g, part, out)
        middle, bend = _middle(g, part[along >= out], ratio)
        return _Limb(root, middle, bend, g.xy[part[-1]].copy(), float((root - base) @ image_left))

    arms = [limb(p, at, j1, ratios[0]) for p, at in zip(to_hand, m.arms_at, strict=True)]
    legs = [limb(p, m.legs_at, j2, ratios[1]) for p in to_foot]
    c = m.confidence

    def mark(name: str, xy: npt.NDArray[np.float64], conf: float) -> Mark:
        return Mark(names[name], (float(xy[0] * scale), float(xy[1] * scale)), conf)

    orient: list[Mark] = []
    targets: list[Target] = []
    for pair, (root_name, middle_name, end_name) in (
        (arms, ("Arm", "ForeArm", "Hand")),
        (legs, ("UpLeg", "Leg", "Foot")),
    ):
        right, left = sorted(pair, key=lambda x: -x.side)  # front view: the right is on the image's left
        for side, one in (("Right", right), ("Left", left)):
            orient.append(mark(side + root_name, one.root, c * _ROOT_CONFIDENCE))
            via = mark(
                side + middle_name, one.middle, c * (_ROOT_CONFIDENCE if one.bend else RATIO_CONFIDENCE)
            )
            end_mark = mark(side + end_name, one.end, c)
            targets.append(Target(end_mark.joint, end_mark.xy, c, (via,)))
    neck = (arms[0].root + arms[1].root) / 2
    hips = (legs[0].root + legs[1].root) / 2
    orient = [mark("Neck", neck, c * _ROOT_CONFIDENCE), mark("Hips", hips, c * _ROOT_CONFIDENCE), *orient]
    notes = (
        "labelled as a front view (the character's right on the image's left); "
        "a figure seen from behind has left and right the other way round (the mirrored labelling)",
    )
    return Marks(size[0], size[1], tuple(orient), tuple(targets), notes=notes)
