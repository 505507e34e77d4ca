"""A detector's left/right swaps undone: where a frame's marks fit the frames around them
better with every left mark named right and every right one left, they are renamed.

A detector that loses track of which side is which (a figure seen from the side, a fast
turn) swaps the labels on a few frames; posed as given, the limbs cross and the body spins
for those frames. Each marked frame has two labellings, as given and mirrored. The
cheapest over the sequence (``viterbi``) costs, per frame, ``penalty`` for a mirrored one
and, between consecutive marked frames, the mean distance the marks they share move,
both over the figure's size in pixels: a swap is taken only where the marks jump to the
other side and back. A whole sequence seen from behind keeps its labels (nothing jumps);
the orientation's depth mirror is what answers that. Interpolated frames are filled again
from the renamed marks.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from ..actor import Actor
from ..actors.prior import role_joints
from ..request import PoseRequest, parse_request
from .marks import Key, MarkedFrames, fill_frames, frame_request, mark_tracks, marks_of
from .viterbi import viterbi

__all__ = ["SWAP_PENALTY", "mirror_names", "mirrored_request", "unswap"]

FloatArray = npt.NDArray[np.float64]

SWAP_PENALTY = 0.01
"""What a mirrored labelling costs a frame, in figure sizes of mean mark motion."""


def mirror_names(actor: Actor) -> dict[str, str]:
    """Each of ``actor``'s joints with a left or right role -> the joint of the same role
    on the other side."""
    joint_of = role_joints(actor.names, actor.roles)
    out: dict[str, str] = {}
    for role, j in joint_of.items():
        side, part = role[:2], role[2:]
        other = {"l_": "r_", "r_": "l_"}.get(side)
        if other is not None and other + part in joint_of:
            out[actor.names[j]] = actor.names[joint_of[other + part]]
    return out


def _renamed(key: Key, names: Mapping[str, str]) -> Key:
    """A mark's key with its joints (all but the kind) renamed by ``names``."""
    return (key[0], *(names.get(j, j) for j in key[1:]))


def mirrored_request(req: PoseRequest, names: Mapping[str, str]) -> PoseRequest:
    """``req`` with every mark's joint renamed by ``names`` (others kept)."""
    return parse_request(frame_request(req, {_renamed(k, names): xy for k, xy in marks_of(req).items()}))


def unswap(
    actor: Actor, marked: MarkedFrames, penalty: float = SWAP_PENALTY
) -> tuple[MarkedFrames, list[bool]]:
    """``marked`` with its swapped frames renamed (see the module's doc), and which were."""
    names = mirror_names(actor)
    given = [t for t, f in enumerate(marked.interpolated) if not f]
    if len(given) < 2 or not names:
        return marked, [False] * len(marked)
    tracks = mark_tracks([marks_of(marked.requests[t]) for t in given])
    xy = tracks.xy
    # The mirrored labelling's marks, in the same columns: each key's renamed key's place.
    mirrored = np.full_like(xy, np.nan)
    for k, c in tracks.columns.items():
        r = tracks.columns.get(_renamed(k, names))
        if r is not None:
            mirrored[:, r] = xy[:, c]
    extent = np.nanmax(xy, axis=1) - np.nanmin(xy, axis=1)
    size = max(float(np.median(extent.max(axis=1))), 1e-9)
    states = (xy, mirrored)

    def moved(a: FloatArray, b: FloatArray) -> FloatArray:
        """Per step, the mean distance the marks present in both frames move, px."""
        d = np.linalg.norm(b[1:] - a[:-1], axis=-1)
        seen = np.isfinite(d)
        return np.where(seen, d, 0.0).sum(axis=1) / np.maximum(seen.sum(axis=1), 1)

    # pairwise[t, i, j]: from frame t in labelling i to frame t + 1 in labelling j
    pairwise = (
        np.array([[moved(states[i], states[j]) for j in (0, 1)] for i in (0, 1)]).transpose(2, 0, 1) / size
    )
    unary = np.tile([0.0, penalty], (len(given), 1))
    path, _ = viterbi(unary, pairwise)
    if not any(path):
        return marked, [False] * len(marked)
    keyframes = {
        t: mirrored_request(marked.requests[t], names) if s else marked.requests[t]
        for t, s in zip(given, path, strict=True)
    }
    requests, interpolated = fill_frames(marked.header, keyframes, len(marked))
    swapped = [False] * len(marked)
    for t, s in zip(given, path, strict=True):
        swapped[t] = bool(s)
    return MarkedFrames(marked.header, requests, interpolated), swapped
