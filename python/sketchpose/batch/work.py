"""What a Dask worker runs: a chunk of items, each posed and written as ``sketchpose
pose``, ``photo`` or ``video`` writes it (``pose_into``, ``photo_into``, ``video_into``
with their defaults), each failure caught and returned
as a :class:`~.manifest.Failure` so that the batch goes on."""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from .manifest import Failure, Item

if TYPE_CHECKING:
    from ..actor import Actor
    from ..request import PoseRequest

__all__ = ["Options", "Outcome", "is_done", "run_chunk", "set_names"]


@dataclass(frozen=True, slots=True)
class Options:
    """What every item shares: the output folder, the pose files asked for, and whether a
    request's picture may lie outside its folder."""

    out: str
    formats: tuple[str, ...] = ()
    image_outside_ok: bool = False


@dataclass(frozen=True, slots=True)
class Outcome:
    """One item's end: ``failure`` is ``None`` when its set was written."""

    line: int
    id: str
    failure: Failure | None
    seconds: float


def is_done(out: Path, names: Sequence[str]) -> bool:
    """Whether the folder ``out`` holds a whole set (every one of ``names``, as files).
    Sets are switched in whole (see ``atomic.atomic_folder``), so a set that a killed run
    left half written is a temporary folder beside ``out``, never ``out`` itself."""
    try:
        present = {e.name for e in os.scandir(out) if e.is_file()}
    except OSError:
        return False
    return all(n in present for n in names)


@lru_cache(maxsize=32)
def _actor(path: str | None, stamp: tuple[int, int] | None) -> Actor:
    """The default actor (``path`` None) once per worker; a rig file's again only when it
    changed (``stamp``: its mtime and size). As ``outputs.actor_for`` builds them."""
    from ..actor import Actor

    del stamp
    return Actor.default() if path is None else Actor.load(Path(path))


def _actor_of(req: PoseRequest, base: Path) -> Actor:
    if req.actor == "default":
        return _actor(None, None)
    path = Path(req.actor) if os.path.isabs(req.actor) else base / req.actor
    try:
        st = path.stat()
        stamp: tuple[int, int] | None = (st.st_mtime_ns, st.st_size)
    except OSError:
        stamp = None  # Actor.load says what is wrong
    return _actor(str(path), stamp)


def set_names(item: Item, formats: Sequence[str]) -> list[str]:
    """The files of the set that ``item`` writes: a pose's (a request's or a photo's, with
    the pose files of ``formats``) or a sequence's."""
    if item.kind == "video":
        from ..sequence.outputs import OUTPUTS
        from ..sequence.video import VIDEO_INTO_OUTPUTS

        return [name for key in VIDEO_INTO_OUTPUTS for name in OUTPUTS[key]] + ["marks.jsonl"]
    from ..outputs import output_names

    return output_names(formats)


def _pose(item: Item, options: Options) -> None:
    from ..outputs import photo_into, pose_into, read_request
    from ..request import parse_request
    from ..sequence.video import video_into

    out = Path(options.out) / item.id
    if item.kind == "image":
        photo_into(Path(str(item.path)), out, None, options.formats)
    elif item.kind == "video":
        video_into(Path(str(item.path)), out)
    else:
        base = Path(item.base)
        req = read_request(Path(item.path)) if item.path is not None else parse_request(item.request or {})
        pose_into(req, base, out, _actor_of(req, base), options.formats, options.image_outside_ok)


def _one(item: Item, options: Options) -> Outcome:
    start = time.perf_counter()
    failure: Failure | None = None
    try:
        _pose(item, options)
    except InputError as e:
        failure = Failure.of(item.line, item.id, e)
    except OSError as e:
        where = f"{e.filename}: " if e.filename else ""
        failure = Failure(item.line, item.id, "output", f"line {item.line}: output: {where}{e.strerror or e}")
    except Exception as e:  # a defect of sketchpose: recorded, and the batch goes on
        first = str(e).splitlines()[0] if str(e) else ""
        failure = Failure(
            item.line, item.id, None, f"line {item.line}: internal error: {type(e).__name__}: {first}"
        )
    return Outcome(item.line, item.id, failure, time.perf_counter() - start)


def run_chunk(items: Sequence[Item], options: Options) -> list[Outcome]:
    """Poses ``items`` one after another on this worker; never raises for an item."""
    return [_one(item, options) for item in items]
