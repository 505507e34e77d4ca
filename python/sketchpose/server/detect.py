"""``POST /api/detect``: the marks of the person (or the drawn figure) in an uploaded
picture, as ``sketchpose detect`` finds them (:func:`sketchpose.detect`), for the page's
*Detect marks*. The picture is written to a private temporary file, read bounded there and
removed; nothing leaves the machine (the detector's own metrics are blocked,
``detect/landmarker.py``)."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Any, BinaryIO

from ..detect import DETECT_KINDS, MissingExtraError, detect
from ..detect.image import MAX_IMAGE_BYTES
from ..errors import InputError
from .errors import ApiError

__all__ = ["detect_upload"]


def detect_upload(name: str, file: BinaryIO, kind: str, person: int | None) -> dict[str, Any]:
    """The marks document (``Marks.document``) of the upload ``file`` called ``name``.
    Raises ``ApiError``: 413 over ``MAX_IMAGE_BYTES``, 501 when the photo extra is not
    installed on the server; the detector's ``InputError`` otherwise (400)."""
    if kind not in DETECT_KINDS:
        raise ApiError(400, "InputError", "kind", f"is one of {', '.join(DETECT_KINDS)}, got {kind!r:.40}")
    folder = Path(tempfile.mkdtemp(prefix="sketchpose-detect-"))  # mode 0700: private
    try:
        path = folder / "picture"
        with path.open("wb") as out:
            copied = _copy_bounded(file, out)
        if copied > MAX_IMAGE_BYTES:
            raise ApiError(413, "TooLarge", "file", f"{Path(name).name}: over {MAX_IMAGE_BYTES:,} bytes")
        try:
            marks = detect(path, kind=kind, person=person)
        except MissingExtraError as e:
            raise ApiError(501, "MissingExtra", e.field, e.problem) from None
        except InputError as e:  # the problem may name the private file: the user knows its name
            raise ApiError(
                400, type(e).__name__, e.field, e.problem.replace(str(path), Path(name).name)
            ) from None
        return marks.document()
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _copy_bounded(src: BinaryIO, dst: BinaryIO) -> int:
    """Copies at most one byte past ``MAX_IMAGE_BYTES``; returns how many were copied."""
    copied = 0
    while copied <= MAX_IMAGE_BYTES:
        chunk = src.read(min(1 << 20, MAX_IMAGE_BYTES + 1 - copied))
        if not chunk:
            break
        dst.write(chunk)
        copied += len(chunk)
    return copied
