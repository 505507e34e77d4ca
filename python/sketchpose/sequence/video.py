"""A video file or a folder of frames turned into a sequence's set: its marks found with
the photo detector on every frame (``frames.py``), posed over the whole sequence
(``temporal.py``) and written (``outputs.py``). What ``sketchpose video`` and a batch's
``video`` items share."""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import orjson

from .frames import Detected, Frames, detect_marks, open_frames
from .marks import MarkedFrames, parse_marks
from .outputs import DEFAULT_OUTPUTS, write_sequence
from .temporal import SequenceOptions, solve_sequence

if TYPE_CHECKING:
    from ..actor import Actor

__all__ = ["VIDEO_INTO_OUTPUTS", "DetectedVideo", "detect_video", "video_into"]


VIDEO_INTO_OUTPUTS = (*DEFAULT_OUTPUTS, "overlay")
"""What :func:`video_into` writes (``OUTPUTS`` names), beside the detected ``marks.jsonl``."""


@dataclass(frozen=True, slots=True)
class DetectedVideo:
    """A video's frames and their detected marks: as a marks file's bytes (``marks.jsonl``
    in the set), parsed, and what the detector found (``found``); the actor they are for."""

    frames: Frames
    marked: MarkedFrames
    marks: bytes
    found: Detected
    actor: Actor


def detect_video(
    path: Path,
    out: Path,
    actor: str | None = None,
    *,
    fps: float | None = None,
    start: int = 0,
    end: int | None = None,
    progress: Callable[[int, int | None], None] = lambda done, total: None,
) -> DetectedVideo:
    """The marks of every frame of the video or frames folder ``path`` (``fps``, ``start``
    and ``end`` as ``open_frames`` takes them), for ``actor`` (a rig file's path; ``None``,
    the default actor), whose set goes to ``out``. ``progress(done, total)`` after each frame (``total``:
    ``Frames.count``). Raises ``InputError``: ``input`` for what is not a video, ``--start``, ``--end``
    or ``--fps`` out of bounds, or the photo extra missing."""
    from ..actor import Actor
    from .frames import photo_detector  # at call time: MediaPipe is optional

    # imageio-ffmpeg logs a rotated video's turned size as a warning: not the user's concern
    logging.getLogger("imageio_ffmpeg").setLevel(logging.ERROR)
    frames = open_frames(path, fps, start, end)
    posed = Actor.load(actor) if actor else Actor.default()
    detector = photo_detector(posed)
    # The marks file sits in the set: a rig path in it is read from there.
    rig = actor not in (None, "default")
    name = Path(os.path.relpath(Path(str(actor)).resolve(), out.resolve())).as_posix() if rig else "default"
    found = detect_marks(frames, detector, name, lambda done: progress(done, frames.count))
    lines = [orjson.dumps(line) for line in found.lines]
    return DetectedVideo(frames, parse_marks(lines), b"\n".join(lines) + b"\n", found, posed)


def video_into(path: Path, out: Path, actor: str | None = None) -> list[Path]:
    """``sketchpose video PATH -o OUT [--actor ACTOR]`` with its defaults: the marks
    detected, the sequence posed at the video's rate and its default set, with the overlay
    on the frames, written into ``out``. Returns the paths written."""
    video = detect_video(path, out, actor)
    seq = solve_sequence(video.actor, video.marked, SequenceOptions(fps=video.frames.fps))
    written, _ = write_sequence(
        seq,
        out,
        str(path),
        outputs=VIDEO_INTO_OUTPUTS,
        marks=video.marks,
        backgrounds=video.frames.__iter__,
    )
    return written
