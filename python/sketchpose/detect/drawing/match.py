"""The humanoid in the stroke graph: which ends are the head, the hands and the feet.

The paper's homomorphism from the drawing's graph to the skeleton's, found by scoring
every choice of five ends (a head ``h``, an unordered pair of hands, an unordered pair of
feet) in the graph's tree metric ``d``. On the path from the head to a foot ``f``, an end
``x`` leaves at ``t(x) = (d(h,x) + d(h,f) - d(x,f)) / 2`` from the head. The terms:

- **attachment order**: on the path to each foot, both arms leave before the other leg
  does (the arms meet nearer the head; each arm may leave at its own point), and the two
  hands' paths meet no farther from the head than the arms leave (two spurs of one hand are
  not two arms);
- **length ratios**: the two arms alike, the two legs alike, and arm to leg near the actor's
  ratio (``ARM_TO_LEG``) within a factor of about two (the spine is left out: the medial
  axis of a filled torso shortens it to almost nothing);
- **coverage**: the five explain as much of the skeleton as they can (so a finger or the
  corner of a cone is not taken for a leg);
- **the head**: the widest of the five ends (the disc of a drawn head: the widest point
  on its side of the arms, against each limb's widest point on its own), and above the
  feet (drawings stand upright, as AnimatedDrawings assumes).

Left and right are not decided here (``place.py`` applies the symmetry rule).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .graph import StrokeGraph

__all__ = [
    "ARM_TO_LEG",
    "CONFIDENCE_MARGIN",
    "RATIO_SPREAD",
    "SAME_END",
    "WEIGHTS",
    "Match",
    "match_humanoid",
]

ARM_TO_LEG = 0.78 / 0.955
"""The default actor's arm from the spine to the hand (clavicle, upper arm, forearm: 0.78 m)
over its leg from the hips' centre to the ankle (0.088 m across, 0.867 m down)."""

RATIO_SPREAD = float(np.log(2.0))
"""How far (a factor, in log) a drawing's arm-to-leg ratio may stray at one unit of cost."""

WEIGHTS = {"coverage": 3.0, "symmetry": 1.0, "ratios": 0.5, "topology": 5.0, "upright": 2.0, "head": 1.0}
"""Each term's weight in the cost. Chosen on synthetic stick figures and by what each term
must outweigh: a misfit of the topology (weighed per figure size) dominates, coverage next
(the five limbs span most of a figure), upright before the head's width."""

SAME_END = 0.1
"""Two ends that part (seen from the head) within this share of the figure's extent of
both are one end for the confidence: spurs of one hand read the figure the same way."""

CONFIDENCE_MARGIN = 0.5
"""The cost margin to the runner-up with other roles at which the confidence is 1 - 1/e."""


@dataclass(frozen=True, slots=True)
class Match:
    """The chosen ends (indices into ``StrokeGraph.ends``): ``head``, ``hands`` and ``feet``
    (pairs, unordered); the path lengths from the head to where each arm leaves the spine
    (``arms_at``) and where the legs part (``legs_at``); ``confidence`` in [0, 1] (from the
    margin to the best choice with other roles) and the ``cost``."""

    head: int
    hands: tuple[int, int]
    feet: tuple[int, int]
    arms_at: tuple[float, float]
    legs_at: float
    confidence: float
    cost: float


class _Widest:
    """The widest skeleton point within a reach of each end: the largest ``width[x]`` over
    pixels ``x`` whose disc stays within the reach (``dist(end, x) + width[x] <= reach``),
    so the body a limb leaves does not count for the limb."""

    def __init__(self, g: StrokeGraph) -> None:
        key = g.dist + g.width[None, :]
        order = np.argsort(key, axis=1)
        self.key = np.take_along_axis(key, order, axis=1)
        self.best = np.maximum.accumulate(g.width[order], axis=1)

    def __call__(self, end: npt.NDArray[np.intp], reach: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        out = np.empty(len(end))
        for e in np.unique(end):
            sel = end == e
            i = np.searchsorted(self.key[e], reach[sel], side="right") - 1
            out[sel] = np.where(i >= 0, self.best[e, np.maximum(i, 0)], 0.0)
        return np.maximum(out, 0.5)


def _terms(g: StrokeGraph) -> tuple[dict[str, npt.NDArray[np.intp]], dict[str, npt.NDArray[np.float64]]]:
    """Every choice of five distinct ends (``h``, ``a1 < a2``, ``f1 < f2``) and its cost
    terms, unweighted, with where the arms leave (``t1``, ``t2``) and the legs part (``jl``)."""
    k = len(g.ends)
    d = g.between()
    xy = g.xy[g.ends]
    scale = float(np.ptp(g.xy, axis=0).max()) + 1.0
    pairs = np.array(list(itertools.combinations(range(k), 2)))
    h, p, q = (a.ravel() for a in np.meshgrid(np.arange(k), np.arange(len(pairs)), np.arange(len(pairs))))
    a1, a2, f1, f2 = pairs[p, 0], pairs[p, 1], pairs[q, 0], pairs[q, 1]
    ok = (h != a1) & (h != a2) & (h != f1) & (h != f2) & (a1 != f1) & (a1 != f2) & (a2 != f1) & (a2 != f2)
    h, a1, a2, f1, f2 = h[ok], a1[ok], a2[ok], f1[ok], f2[ok]

    def leaves(x: npt.NDArray[np.intp], f: npt.NDArray[np.intp]) -> npt.NDArray[np.float64]:
        return (d[h, x] + d[h, f] - d[x, f]) / 2

    jl = leaves(f2, f1)  # where the legs part (the same on either foot's path)
    t1 = np.minimum(leaves(a1, f1), leaves(a1, f2))
    t2 = np.minimum(leaves(a2, f1), leaves(a2, f2))
    hands_meet = (d[h, a1] + d[h, a2] - d[a1, a2]) / 2
    order = (
        np.maximum(0.0, np.maximum(leaves(a1, f1), leaves(a2, f1)) - jl)
        + np.maximum(0.0, np.maximum(leaves(a1, f2), leaves(a2, f2)) - jl)
        + np.maximum(0.0, hands_meet - np.maximum(t1, t2))
    )
    arm1, arm2 = d[h, a1] - t1, d[h, a2] - t2
    leg1, leg2 = d[h, f1] - jl, d[h, f2] - jl
    top = np.minimum(t1, t2)
    span = np.maximum(jl, top) + arm1 + arm2 + leg1 + leg2
    tiny = 0.02 * scale

    def log_ratio(x: npt.NDArray[np.float64], y: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.log(np.maximum(x, tiny) / np.maximum(y, tiny))

    symmetry = log_ratio(arm1, arm2) ** 2 + log_ratio(leg1, leg2) ** 2
    ratios = ((log_ratio(arm1 + arm2, leg1 + leg2) - np.log(ARM_TO_LEG)) / RATIO_SPREAD) ** 2
    up = xy[h] - (xy[f1] + xy[f2]) / 2
    upright = (1 + up[:, 1] / np.maximum(np.hypot(up[:, 0], up[:, 1]), 1e-9)) / 2  # 0 when the head is above
    widest = _Widest(g)
    limbs = np.maximum.reduce([widest(a1, arm1), widest(a2, arm2), widest(f1, leg1), widest(f2, leg2)])
    head = np.clip(np.log(widest(h, top) / limbs), -1, 1)
    ends = {"h": h, "a1": a1, "a2": a2, "f1": f1, "f2": f2}
    terms = {
        "coverage": -span / max(g.length, 1.0),
        "symmetry": symmetry,
        "ratios": ratios,
        "topology": order / scale,
        "upright": upright,
        "head": -head,
        "t1": t1,
        "t2": t2,
        "jl": jl,
    }
    return ends, terms


def match_humanoid(g: StrokeGraph) -> Match | None:
    """The best head, hands and feet, or ``None`` when the graph has fewer than five ends."""
    if len(g.ends) < 5:
        return None
    e, t = _terms(g)
    h, a1, a2, f1, f2 = e["h"], e["a1"], e["a2"], e["f1"], e["f2"]
    cost = sum(w * t[name] for name, w in WEIGHTS.items())
    best = int(cost.argmin())
    # the runner-up reads the limbs otherwise: a hand or a foot lies away from the best's
    # (another spur of the same hand, or of the head, is the same reading)
    d = g.between()
    hb, ab1, ab2, fb1, fb2 = h[best], a1[best], a2[best], f1[best], f2[best]
    parts = (d + d[:, hb][:, None] - d[hb, :][None, :]) / 2  # from i to where i and j part
    near = np.maximum(parts, parts.T) < SAME_END * (float(np.ptp(g.xy, axis=0).max()) + 1.0)
    same = (near[a1, ab1] & near[a2, ab2]) | (near[a1, ab2] & near[a2, ab1])
    same &= (near[f1, fb1] & near[f2, fb2]) | (near[f1, fb2] & near[f2, fb1])
    other = ~same
    margin = float(cost[other].min() - cost[best]) if other.any() else np.inf
    return Match(
        int(h[best]),
        (int(a1[best]), int(a2[best])),
        (int(f1[best]), int(f2[best])),
        (float(t["t1"][best]), float(t["t2"][best])),
        float(t["jl"][best]),
        float(1 - np.exp(-margin / CONFIDENCE_MARGIN)),
        float(cost[best]),
    )
