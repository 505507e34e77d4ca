"""Files that a request or a rig names (``image.path``, a glTF buffer's ``uri``): followed
only inside the naming file's own folder, after resolving links, and only to a regular
file of bounded size. A hostile request or rig then cannot make sketchpose read
``/etc/shadow``, wait forever on a FIFO or fill memory from ``/dev/zero``.

Each check raises ``NotLocal`` with a one-line reason; the caller names the field.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["NotLocal", "local_file", "read_local_file"]


class NotLocal(Exception):
    """A file that may not be read: outside its folder, not regular, too large, absent."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _check(name: str, st: os.stat_result, limit: int) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise NotLocal(f"{name!r} is {_kind(st.st_mode)}, not a regular file")
    if st.st_size > limit:
        raise NotLocal(f"{name!r} is {st.st_size / 1e6:.1f} MB, more than the {limit / 1e6:g} MB allowed")


def local_file(folder: Path, name: str, *, limit: int, outside_ok: bool = False, how: str = "") -> Path:
    """``name`` (relative to ``folder``, or absolute) resolved, after checking that it lies
    inside ``folder`` (unless ``outside_ok``; ``how`` names the option that allows it) and
    is a regular file of at most ``limit`` bytes. Nothing is opened."""
    try:
        base = folder.resolve()
        target = (base / name).resolve()
    except (OSError, RuntimeError) as e:  # a link loop (RuntimeError before Python 3.13)
        raise NotLocal(f"{name!r} cannot be resolved ({getattr(e, 'strerror', None) or e})") from None
    if not outside_ok and not target.is_relative_to(base):
        allow = f" ({how} allows it)" if how else ""
        raise NotLocal(f"{name!r} is outside the folder {str(base)!r}; only files in it are read{allow}")
    try:
        st = target.stat()
    except FileNotFoundError:
        raise NotLocal(f"{name!r} does not exist (relative to {str(base)!r})") from None
    except OSError as e:
        raise NotLocal(f"{name!r} cannot be read ({e.strerror or e})") from None
    _check(name, st, limit)
    return target


def read_local_file(folder: Path, name: str, *, limit: int) -> bytes:
    """The bytes of ``local_file(folder, name)``. The opened file is checked again, so a
    file swapped in after the check is still refused; a FIFO's open does not block."""
    path = local_file(folder, name, limit=limit)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError as e:
        raise NotLocal(f"{name!r} cannot be read ({e.strerror or e})") from None
    with os.fdopen(fd, "rb") as f:
        _check(name, os.fstat(fd), limit)
        data = f.read(limit + 1)  # /proc files claim a size of 0
    if len(data) > limit:
        raise NotLocal(f"{name!r} is more than the {limit / 1e6:g} MB allowed")
    return data
