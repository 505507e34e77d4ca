"""A marks file (``marks.jsonl``): one request v1 per line, one line per frame.

The first line carries the whole request (image, camera, actor, solutions, method); a
later line may carry only ``orient`` and ``targets`` (anything else it names must equal
the first line's: one camera and one actor per sequence). A line ``{}`` is a frame
without marks: between two marked frames its marks are interpolated linearly (each mark
that both have), before the first or after the last the nearest marked frame's are held,
and the frame is reported as interpolated. The first frame too may be without marks: its
line then carries the request's other fields and neither ``orient`` nor ``targets`` (as
``sketchpose video`` writes it where the detector found nobody in the first frame).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..request import PoseRequest, parse_request

__all__ = [
    "MAX_FRAMES",
    "Key",
    "MarkedFrames",
    "Tracks",
    "fill_frames",
    "frame_request",
    "mark_tracks",
    "marks_of",
    "parse_marks",
    "read_marks",
]

MAX_FRAMES = 1_000_000
"""The most frames a marks file may hold (an hour at 240 fps and more)."""

_FRAME_KEYS = ("orient", "targets")
_SHARED_KEYS = (
    "version",
    "actor",
    "image",
    "camera",
    "solutions",
    "method",
    "proportions",
    "rank_by",
    "torso",
)

Key = tuple[str, ...]
"""A mark's place in a request: ``("orient", joint)``, ``("target", joint)`` or
``("via", target, joint)``."""


@dataclass(frozen=True)
class MarkedFrames:
    """The frames of a marks file: ``requests[k]`` is frame ``k``'s request (interpolated
    frames included), ``interpolated[k]`` whether its marks were interpolated."""

    header: PoseRequest
    requests: list[PoseRequest]
    interpolated: list[bool]

    def __len__(self) -> int:
        return len(self.requests)


def _where(line: int) -> str:
    return f"line {line} (frame {line - 1})"


def marks_of(req: PoseRequest) -> dict[Key, tuple[float, float]]:
    out: dict[Key, tuple[float, float]] = {("orient", m.joint): (m.xy[0], m.xy[1]) for m in req.orient}
    for t in req.targets:
        out[("target", t.joint)] = (t.xy[0], t.xy[1])
        for v in t.via:
            out[("via", t.joint, v.joint)] = (v.xy[0], v.xy[1])
    return out


@dataclass(frozen=True)
class Tracks:
    """Every mark's place over frames: ``columns`` each mark's key -> its column in ``xy``
    ``(frames, marks, 2)`` (NaN where a frame has no such mark), and ``layouts`` the frames
    by their marks' keys, in each frame's order (to read a frame's row back in one step)."""

    columns: dict[Key, int]
    xy: npt.NDArray[np.float64]
    layouts: dict[tuple[Key, ...], list[int]]


def mark_tracks(per_frame: Sequence[Mapping[Key, tuple[float, float]]]) -> Tracks:
    """The :class:`Tracks` of each frame's ``marks_of``."""
    columns: dict[Key, int] = {}
    for marks in per_frame:
        for k in marks:
            columns.setdefault(k, len(columns))
    xy = np.full((len(per_frame), len(columns), 2), np.nan)
    layouts: dict[tuple[Key, ...], list[int]] = {}
    for t, marks in enumerate(per_frame):
        layouts.setdefault(tuple(marks), []).append(t)
    for layout, frames in layouts.items():
        xy[np.ix_(frames, [columns[k] for k in layout])] = [list(per_frame[t].values()) for t in frames]
    return Tracks(columns, xy, layouts)


def frame_request(header: PoseRequest, marks: Mapping[Key, Sequence[float]]) -> dict[str, Any]:
    """The request, as JSON data, of ``header`` with ``marks`` in place of its own (in the
    order ``marks`` has them)."""
    orient = [{"joint": k[1], "xy": list(xy)} for k, xy in marks.items() if k[0] == "orient"]
    targets: dict[str, dict[str, Any]] = {}
    for k, xy in marks.items():
        if k[0] == "target":
            targets[k[1]] = {"joint": k[1], "xy": list(xy), "via": []}
    for k, xy in marks.items():
        if k[0] == "via" and k[1] in targets:
            targets[k[1]]["via"].append({"joint": k[2], "xy": list(xy)})
    body = header.to_json()
    body["orient"], body["targets"] = orient, list(targets.values())
    return body


def _interpolate(header: PoseRequest, before: PoseRequest, after: PoseRequest, t: float) -> PoseRequest:
    a, b = marks_of(before), marks_of(after)
    marks = {k: tuple((1 - t) * np.asarray(xy) + t * np.asarray(b[k])) for k, xy in a.items() if k in b}
    return parse_request(frame_request(header, marks))


def parse_marks(lines: Sequence[str | bytes], actor: str | None = None) -> MarkedFrames:
    """The frames of a marks file's lines; ``actor`` replaces the first line's. A bad line
    raises one ``InputError`` whose field names the line, the frame and the request field
    (``line 5 (frame 4): orient[2].xy``)."""
    if len(lines) > MAX_FRAMES:
        raise InputError("marks", f"{len(lines)} frames; at most {MAX_FRAMES}")
    if not lines:
        raise InputError("marks", "the file is empty: it needs one request v1 per line")
    keyframes: dict[int, PoseRequest] = {}
    header: PoseRequest | None = None
    shared: dict[str, Any] | None = None
    first: dict[str, Any] = {}
    for n, text in enumerate(lines, start=1):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise InputError(_where(n), f"not JSON ({e.msg} at column {e.colno})") from None
        except UnicodeDecodeError:
            raise InputError(_where(n), "not UTF-8 text") from None
        if not isinstance(data, dict):
            raise InputError(
                _where(n), f"must be a JSON object (a request v1 or {{}}), not {type(data).__name__}"
            )
        if shared is None:
            first, shared = _first_line(data, n, actor)
            if "orient" not in first and "targets" not in first:
                continue  # a first frame without marks: the sequence's fields only
            try:
                header = parse_request(first)
            except InputError as e:
                raise InputError(f"{_where(n)}: {e.field}", e.problem) from None
            shared = {k: v for k, v in header.to_json().items() if k in _SHARED_KEYS}
            keyframes[0] = header
            continue
        if not data:
            continue
        for k, v in data.items():
            if k in _FRAME_KEYS:
                continue
            if k not in _SHARED_KEYS:
                raise InputError(f"{_where(n)}: {k}", "unknown field; a frame carries orient and targets")
            if k == "actor" and actor is not None:
                continue
            if v != first.get(k):
                raise InputError(f"{_where(n)}: {k}", "differs from the first line's: a sequence has one")
        if "orient" not in data:
            raise InputError(f"{_where(n)}: orient", "required in a marked frame (or {} for none)")
        try:
            keyframes[n - 1] = parse_request({**shared, **{k: data[k] for k in _FRAME_KEYS if k in data}})
        except InputError as e:
            raise InputError(f"{_where(n)}: {e.field}", e.problem) from None
        if header is None:
            header = keyframes[n - 1]
    if header is None:
        raise InputError("marks", "no frame has marks: at least one line needs orient (five marks or more)")
    requests, interpolated = fill_frames(header, keyframes, len(lines))
    return MarkedFrames(header, requests, interpolated)


def _first_line(data: dict[str, Any], n: int, actor: str | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """The first line's request data (``actor`` put in; the actor's bone lengths) and the
    fields that every frame shares, as given."""
    if actor is not None:
        data = {**data, "actor": actor}
    # One skeleton for the whole clip: a drawing's bone lengths would change per frame,
    # and an animation on the rig (BVH offsets, a GLB's bones) keeps its own.
    if data.get("proportions", "actor") != "actor":
        raise InputError(
            f"{_where(n)}: proportions",
            f"a sequence keeps the actor's bone lengths; got {data['proportions']!r} (leave it out)",
        )
    data = {**data, "proportions": "actor"}
    if "orient" not in data and "targets" not in data:  # (a whole request: parse_request checks it)
        for k in ("version", "image"):
            if k not in data:
                raise InputError(
                    f"{_where(n)}: {k}", "required: the first line carries the request, with or without marks"
                )
        for k in data:
            if k not in _SHARED_KEYS:
                raise InputError(f"{_where(n)}: {k}", "unknown field of a request v1")
    return data, {k: v for k, v in data.items() if k in _SHARED_KEYS}


def fill_frames(
    header: PoseRequest, keyframes: dict[int, PoseRequest], frames: int
) -> tuple[list[PoseRequest], list[bool]]:
    """Every frame's request: a keyframe's own, else interpolated between the keyframes
    around it, or the nearest one's held before the first and after the last."""
    marked = sorted(keyframes)
    requests: list[PoseRequest] = []
    interpolated: list[bool] = []
    nxt = 0  # keyframes before frame k
    for k in range(frames):
        if k in keyframes:
            requests.append(keyframes[k])
            interpolated.append(False)
            nxt += 1
            continue
        if nxt == 0 or nxt == len(marked):
            requests.append(keyframes[marked[max(nxt - 1, 0)]])
        else:
            before, after = marked[nxt - 1], marked[nxt]
            requests.append(
                _interpolate(header, keyframes[before], keyframes[after], (k - before) / (after - before))
            )
        interpolated.append(True)
    return requests, interpolated


def read_marks(path: str | Path, actor: str | None = None) -> MarkedFrames:
    """``parse_marks`` of a file's lines (blank lines at the end are not frames)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise InputError("marks", f"cannot read {p}: {e.strerror}") from None
    lines = data.split(b"\n")
    while lines and not lines[-1].strip():
        lines.pop()
    return parse_marks(lines, actor)
