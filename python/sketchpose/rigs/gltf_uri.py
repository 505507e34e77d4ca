"""A glTF file's external references (``buffers[i].uri``, ``images[i].uri``).

Reading a rig needs only its node tree, and pygltflib's ``load`` reads only the file
itself, so a reference is followed only when a posed copy is written, and then by
``buffer_bytes`` alone (never by pygltflib's ``convert_buffers``, which opens whatever
the file names): a ``data:`` URI, or a file inside the rig's own folder (after resolving
links), regular and of bounded size. An uploaded rig has no folder of its own, so the
server refuses every external reference with ``embedded_only``.
"""

from __future__ import annotations

import base64
import binascii
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

from ..errors import RigError
from ..local_file import NotLocal, read_local_file

__all__ = ["MAX_BUFFER_BYTES", "buffer_bytes", "embedded_only"]

MAX_BUFFER_BYTES = 256 * 10**6
"""The largest external ``.bin`` buffer read."""


def buffer_bytes(uri: Any, folder: Path, where: str) -> bytes:
    """The data of a buffer ``uri`` of a glTF file in ``folder``; ``where`` names the field."""
    if not isinstance(uri, str):
        raise RigError(f"{where}: expected a URI string, got {uri!r:.60}")
    if uri.startswith("data:"):
        header, _, payload = uri.partition(",")
        if not header.endswith(";base64"):
            raise RigError(f"{where}: a data URI that is not base64")
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise RigError(f"{where}: a data URI whose base64 is damaged") from None
    try:
        scheme = urlsplit(uri).scheme
    except ValueError:  # a malformed URL ("http://[::1")
        scheme = "?"
    if scheme:
        raise RigError(f"{where}: {uri[:60]!r}: only data: URIs and paths beside the file are read")
    try:
        return read_local_file(folder, unquote(uri), limit=MAX_BUFFER_BYTES)
    except NotLocal as e:
        raise RigError(f"{where}: {e}") from None


def embedded_only(gltf: Any, where: str) -> None:
    """Refuses a glTF whose buffers or images refer to files: an upload comes alone."""
    for kind in ("buffers", "images"):
        for i, item in enumerate(getattr(gltf, kind, None) or []):
            uri = getattr(item, "uri", None)
            if uri and not (isinstance(uri, str) and uri.startswith("data:")):
                raise RigError(
                    f"{where}: {kind}[{i}].uri: external buffer/image references are not allowed "
                    "in an upload; embed them (GLB)"
                )
