"""What ``sketchpose compare`` is given: ``clip.bvh:FRAME``, or a JSON file that is a
``pose.json``, a page's exported pose or a saved session; each read whole before anything
is written, every problem one ``InputError`` naming the file and its field."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from .bvh_frame import pose_of_frame
from .pose import ComparedPose
from .pose_file import pose_of_file
from .session import SESSION_FORMAT, pose_of_session

if TYPE_CHECKING:
    from ..actor import Actor

MAX_FILE_BYTES = 200 * 10**6
"""The largest file read: a session carries its picture."""

_FRAME = re.compile(r"^(?P<path>.+\.bvh):(?P<frame>-?\d+)$", re.IGNORECASE)


def pose_of_json(source: str, text: str | bytes, actor: Actor, rig_sha256: str | None = None) -> ComparedPose:
    """The pose in a JSON file's ``text``: a session (posed on ``actor`` if it names that
    rig, whose file's SHA-256 is ``rig_sha256``), a page's pose or a ``pose.json``, both
    of ``actor``."""
    try:
        data = json.loads(text)
    except RecursionError:
        raise InputError(source, "the JSON is nested too deeply") from None
    except ValueError as e:
        raise InputError(source, f"not JSON ({str(e).split(';')[0]})") from None
    if not isinstance(data, dict):
        raise InputError(source, "not a pose.json, a page's pose or a session (expected a JSON object)")
    if data.get("format") == SESSION_FORMAT:
        return pose_of_session(source, data, actor if actor.binding else None, rig_sha256)
    return pose_of_file(source, data, actor)


def _read(path: Path) -> bytes:
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise InputError(str(path), f"larger than {MAX_FILE_BYTES // 10**6} MB")
        return path.read_bytes()
    except OSError as e:
        raise InputError(str(path), f"cannot read it: {e.strerror or e}") from None


def read_pose(spec: str, actor: Actor, rig_sha256: str | None = None) -> ComparedPose:
    """One side of a comparison: ``clip.bvh:FRAME`` (frames from 0), or a JSON file whose
    poses are of ``actor`` (see :func:`pose_of_json`)."""
    from ..actor import Actor

    frame = _FRAME.match(spec)
    if frame:
        path = Path(frame["path"])
        _read(path)  # an unreadable file is named as such, before the rig reader's words
        return pose_of_frame(spec, Actor.load(path), int(frame["frame"]))
    if spec.lower().endswith(".bvh"):
        raise InputError(spec, "a BVH clip needs its frame: clip.bvh:FRAME (from 0)")
    return pose_of_json(spec, _read(Path(spec)), actor, rig_sha256)
