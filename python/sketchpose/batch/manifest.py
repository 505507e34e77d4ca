"""A batch manifest: JSONL, one item per line.

A line is either a request v1 inline (an object with ``"version"``), or an object with
an optional ``"id"`` and exactly one of ``"request"`` (a request file's path, or a
request inline), ``"image"`` (a photo's path: detected and posed as ``sketchpose
photo`` does, with the photo extra) or ``"video"`` (a video's or a frames folder's:
as ``sketchpose video`` with its defaults). Relative paths are read from the
manifest's folder. Blank lines are skipped; lines are numbered from 1 as in an editor.

A line that cannot be an item (not JSON, an unknown key, a bad id, a missing file) is a
:class:`Failure` of that line, naming the field; the rest of the batch goes on. Only a
manifest that cannot be read at all raises :class:`~sketchpose.errors.InputError`.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError, did_you_mean

__all__ = ["KEYS", "RESERVED", "Failure", "Item", "read_manifest"]

KEYS = ("id", "request", "image", "video")
"""The keys of an item line that is not a request inline."""

RESERVED = ("failures.jsonl", "summary.json")
"""Names in the output folder that no item's id may take."""

_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]{0,127}")


@dataclass(frozen=True, slots=True)
class Item:
    """One item to pose: its manifest line, its id (the output folder's name), its kind
    (``request``, ``image`` or ``video``, the key that gave it) and either the request
    inline (decoded JSON) or a file's absolute path: a request file, a photo, or a video
    or folder of frames. ``base`` is the folder that the request's own paths
    (``image.path``, a rig file) are read from."""

    line: int
    id: str
    base: str
    request: dict[str, Any] | None = None
    path: str | None = None
    kind: str = "request"


@dataclass(frozen=True, slots=True)
class Failure:
    """An item that failed: its line, its id (``None`` where the line gave none that
    could be used), the field at fault (``None`` for a defect of sketchpose) and the
    one-line error."""

    line: int
    id: str | None
    field: str | None
    error: str

    def to_json(self) -> dict[str, Any]:
        return {"line": self.line, "id": self.id, "field": self.field, "error": self.error}

    @classmethod
    def of(cls, line: int, id: str | None, e: InputError) -> Failure:
        return cls(line, id, e.field, f"line {line}: {e}")


def _id_of(value: Any, line: int) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise InputError("id", f"must be a string or an integer, got {type(value).__name__}")
    text = str(value)
    if not _ID.fullmatch(text) or text in RESERVED:
        raise InputError(
            "id",
            f"{text!r:.60} cannot name a folder: use 1 to 128 letters, digits, '.', '_' or '-', "
            f"not starting with '.' or '-', and not {' or '.join(RESERVED)}",
        )
    return text


def _item(data: Any, line: int, folder: Path) -> Item:
    if not isinstance(data, dict):
        raise InputError("manifest", f"expected a JSON object, got {type(data).__name__}")
    if "version" in data:  # a request inline; its line number is its id
        return Item(line, str(line), str(folder), request=data)
    unknown = [k for k in data if k not in KEYS]
    if unknown:
        raise InputError(unknown[0], did_you_mean(unknown[0], KEYS, "key") + " (or a request inline)")
    item_id = _id_of(data["id"], line) if "id" in data else str(line)
    given = [k for k in ("request", "image", "video") if k in data]
    if len(given) != 1:
        raise InputError(
            "request", f"an item needs exactly one of 'request', 'image', 'video'; got {len(given)}"
        )
    key = given[0]
    value = data[key]
    if key == "request" and isinstance(value, dict):
        return Item(line, item_id, str(folder), request=value)
    if not isinstance(value, str) or not value:
        raise InputError(key, f"must be a file's path, got {type(value).__name__}")
    path = Path(value) if os.path.isabs(value) else folder / value
    if not (path.is_file() or (key == "video" and path.is_dir())):
        raise InputError(key, f"no such {'file or folder' if key == 'video' else 'file'}: {path}")
    return Item(line, item_id, str(path.parent), path=str(path), kind=key)


def read_manifest(path: Path) -> tuple[list[Item], list[Failure]]:
    """The manifest's items, and the failures of the lines that are none, in line order.
    An id used twice fails on its later lines. Raises ``InputError`` (field
    ``manifest``) when the file cannot be read, or holds no line."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except OSError as e:
        raise InputError("manifest", f"cannot read {path}: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise InputError("manifest", f"{path} is not UTF-8 text (byte {e.start}: {e.reason})") from None
    folder = path.resolve().parent
    items: list[Item] = []
    failures: list[Failure] = []
    seen: dict[str, int] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        try:
            data = json.loads(raw)
        except json.JSONDecodeError as e:
            failures.append(
                Failure(n, None, "manifest", f"line {n}: manifest: not JSON ({e.msg}, column {e.colno})")
            )
            continue
        except RecursionError:
            failures.append(Failure(n, None, "manifest", f"line {n}: manifest: not JSON (nested too deep)"))
            continue
        guess = str(data["id"]) if isinstance(data, dict) and isinstance(data.get("id"), (str, int)) else None
        try:
            item = _item(data, n, folder)
        except InputError as e:
            failures.append(Failure.of(n, guess, e))
            continue
        if item.id in seen:
            failures.append(
                Failure.of(n, item.id, InputError("id", f"{item.id!r} is also line {seen[item.id]}'s id"))
            )
            continue
        seen[item.id] = n
        items.append(item)
    if not items and not failures:
        raise InputError("manifest", f"{path} holds no items")
    return items, failures
