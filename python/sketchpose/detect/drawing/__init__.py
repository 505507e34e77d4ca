"""Marks on a drawing or a stick figure, without photo statistics (issue 11, part 3).

``segment.py`` tells the figure from the paper and fills its closed strokes; ``graph.py``
skeletonises it (scikit-image) into the stroke graph and prunes the outline's spurs;
``match.py`` finds the head, hands and feet by the humanoid's topology (the paper's
homomorphism); ``place.py`` puts the joints along the limbs and applies the symmetry rule.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ...errors import InputError
from ..marks import Marks, joint_names
from .graph import StrokeGraph, stroke_graph
from .match import Match, match_humanoid
from .place import place_marks
from .segment import Figure, figure_mask

if TYPE_CHECKING:
    from ...actor import Actor

__all__ = ["MIN_FIGURE_PX", "WORKING_PX", "Found", "NoFigureError", "Seconds", "detect_drawing", "find"]

WORKING_PX = 512
"""A drawing's longer side is brought down to this before it is skeletonised (marks come
back in the image's own pixels): the strokes of a child's drawing survive it, and the
skeleton's cost grows with the pixels."""

MIN_FIGURE_PX = 48
"""The least extent (height or width, image pixels) of a figure: below it a head, two arms
and two legs are a few strokes' widths apart."""


class NoFigureError(InputError):
    """No figure in the drawing, or one too small, or not a humanoid's five ends."""


@dataclass(frozen=True, slots=True)
class Seconds:
    """Each stage's wall time: ``segment`` (the figure from the paper), ``skeleton`` (the
    stroke graph), ``match`` (the humanoid's ends) and ``place`` (the marks)."""

    segment: float
    skeleton: float
    match: float
    place: float

    @property
    def matching(self) -> float:
        """The skeleton's matching: graph, match and marks (all but the segmentation)."""
        return self.skeleton + self.match + self.place


@dataclass(frozen=True)
class Found:
    """Each stage's outcome, for the evaluation: the ``figure``, its ``graph`` at ``scale``
    image pixels per graph pixel, the ``match``, the ``marks`` and the stages' ``seconds``."""

    figure: Figure
    graph: StrokeGraph
    match: Match
    marks: Marks
    scale: float
    seconds: Seconds


def _working(rgb: npt.NDArray[np.uint8]) -> tuple[npt.NDArray[np.uint8], float]:
    h, w = rgb.shape[:2]
    if max(h, w) <= WORKING_PX:
        return rgb, 1.0
    from PIL import Image

    f = WORKING_PX / max(h, w)
    small = Image.fromarray(rgb).resize((max(1, round(w * f)), max(1, round(h * f))), Image.Resampling.BOX)
    return np.asarray(small), max(h, w) / WORKING_PX


def _ratios(actor: Actor, names: dict[str, str]) -> tuple[float, float]:
    """The actor's upper arm over its arm and thigh over its leg (left side)."""
    rest = actor.rest_positions()

    def at(n: str) -> npt.NDArray[np.float64]:
        return rest[actor.index(names[n])]

    def share(a: str, b: str, c: str) -> float:
        upper, lower = np.linalg.norm(at(b) - at(a)), np.linalg.norm(at(c) - at(b))
        return float(upper / (upper + lower)) if upper + lower > 0 else 0.5

    arm = share("LeftArm", "LeftForeArm", "LeftHand") if "LeftHand" in names else 0.5
    leg = share("LeftUpLeg", "LeftLeg", "LeftFoot") if "LeftFoot" in names else 0.5
    return arm, leg


def find(rgb: npt.NDArray[np.uint8], actor: Actor) -> Found:
    """Every stage on ``rgb`` (an ``(h, w, 3)`` uint8 image). Raises ``NoFigureError``."""
    h, w = rgb.shape[:2]
    t0 = time.perf_counter()
    small, scale = _working(rgb)
    figure = figure_mask(small)
    t1 = time.perf_counter()
    if figure is None:
        raise NoFigureError("image", "no figure found: the image is one tone, with no strokes")
    rows, cols = np.nonzero(figure.mask)
    extent = (max(np.ptp(rows), np.ptp(cols)) + 1) * scale
    if extent < MIN_FIGURE_PX:
        raise NoFigureError(
            "image",
            f"the figure is {extent:.0f} px across, under the {MIN_FIGURE_PX} px that detection needs",
        )
    graph = stroke_graph(figure.mask)
    t2 = time.perf_counter()
    match = match_humanoid(graph)
    t3 = time.perf_counter()
    if match is None:
        raise NoFigureError(
            "image",
            f"no figure found: the drawing's skeleton has {len(graph.ends)} ends, and a figure needs five "
            "(a head, two hands, two feet)",
        )
    names = joint_names(actor)
    marks = place_marks(graph, match, _ratios(actor, names), names, (w, h), scale)
    t4 = time.perf_counter()
    return Found(figure, graph, match, marks, scale, Seconds(t1 - t0, t2 - t1, t3 - t2, t4 - t3))


def detect_drawing(rgb: npt.NDArray[np.uint8], actor: Actor | None = None) -> Marks:
    """The marks of the figure drawn in ``rgb`` (see ``find``)."""
    from ...actor import Actor

    return find(rgb, actor or Actor.default()).marks
