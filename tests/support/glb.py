"""GLB files taken apart and put together by hand, so a test can damage one exactly
(pygltflib's writer would repair, or follow, what the test means to break)."""

from __future__ import annotations

import json
import struct
from typing import Any


def read_glb(data: bytes) -> tuple[dict[str, Any], bytes]:
    """The JSON chunk of a GLB as a document, and everything after it (the BIN chunk)."""
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20 : 20 + length]), data[20 + length :]


def write_glb(doc: dict[str, Any], rest: bytes = b"") -> bytes:
    """A GLB of ``doc`` as its JSON chunk (padded to 4 bytes) followed by ``rest``."""
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text + rest
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body
