"""Atomic writes: a reader sees the old file (or set of files) or the whole new one.

A file is first written to a temporary file in the destination's directory (so the
final rename stays on one file system) and then moved over the destination with
:func:`os.replace`. When writing fails the temporary file is removed and the
destination is left as it was.

A set of files (:func:`atomic_folder`) is written into a fresh folder beside the
destination folder, and the two folders are swapped in one step.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import os
import re
import secrets
import shutil
import stat
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["atomic_folder", "atomic_path", "write_atomic", "write_json_atomic"]

StrPath = str | os.PathLike[str]


def _reserve_temp(path: Path) -> Path:
    """Creates an empty, uniquely named file beside ``path`` (mode 0666 less the umask,
    like an ordinary new file) and returns its path."""
    for _ in range(100):
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"could not create a temporary file beside {path}")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: StrPath) -> Iterator[Path]:
    """Yields a temporary path beside ``path`` for the block to write; when the block
    succeeds the temporary file is flushed to disk and renamed over ``path``
    (:func:`os.replace`), otherwise it is removed and ``path`` is untouched.

    The destination's directory must exist. The temporary file already exists (empty)
    when the block starts; writers that open it for writing simply truncate it.

    >>> with atomic_path("out.png") as tmp:  # doctest: +SKIP
    ...     figure.savefig(tmp, format="png")
    """
    target = Path(os.fspath(path))
    tmp = _reserve_temp(target)
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_atomic(path: StrPath, data: bytes | str) -> None:
    """Writes ``data`` (``str`` is encoded as UTF-8, newlines kept as given) to ``path``
    atomically."""
    if isinstance(data, str):
        payload = data.encode("utf-8")
    elif isinstance(data, (bytes, bytearray, memoryview)):
        payload = bytes(data)
    else:
        raise TypeError(f"write_atomic needs bytes or str, got {type(data).__name__}")
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(payload)


def _json_default(obj: Any) -> Any:
    # NumPy scalars and arrays (without importing NumPy here).
    tolist = getattr(obj, "tolist", None)
    if callable(tolist):
        return tolist()
    raise TypeError(f"Object of type {type(obj).__name__} is not JSON serializable")


def write_json_atomic(path: StrPath, obj: Any) -> None:
    """Writes ``obj`` as JSON (indent 2, UTF-8, a final newline) to ``path`` atomically.

    NaN and infinities are refused (``ValueError``: they are not JSON) before anything
    is written; NumPy scalars and arrays are written as numbers and lists.
    """
    text = json.dumps(obj, indent=2, allow_nan=False, ensure_ascii=False, default=_json_default)
    write_atomic(path, text + "\n")


# Every temporary folder is named .sketchpose-<label>.<pid>.<token>: the pid says whether
# the run that made it is still going, so a later run removes only the leftovers of dead
# runs (killed, or out of power), never the folder of a run writing beside it.
TEMP_PREFIX = ".sketchpose-"
_TEMP = re.compile(r"\.sketchpose-(?P<label>.*)\.(?P<pid>\d+)\.[0-9a-f]{12}")
_RENAME_EXCHANGE = 2  # <linux/fs.h>
_AT_FDCWD = -100
# What renameat2 answers where it cannot swap (an old kernel or C library, a file system
# without RENAME_EXCHANGE, a mount point): then the files are switched one by one.
_NO_SWAP = {errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.EXDEV, errno.EBUSY, errno.EPERM}


def _make_temp_dir(parent: Path, label: str, mode_of: Path | None) -> Path:
    for _ in range(100):
        path = parent / f"{TEMP_PREFIX}{label}.{os.getpid()}.{secrets.token_hex(6)}"
        try:
            os.mkdir(path)  # 0777 less the umask, like a folder that mkdir -p makes
        except FileExistsError:
            continue
        if mode_of is not None:  # the swapped-in folder keeps the old one's permissions
            os.chmod(path, stat.S_IMODE(mode_of.stat().st_mode))
        return path
    raise FileExistsError(f"could not create a temporary folder in {parent}")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _remove_stale(target: Path, started: float) -> None:
    """Removes the temporaries that dead runs left beside ``target`` (the swapped-out
    old set, a half-written new one) and inside it (from a one-by-one switch)."""
    places = [(target.parent, target.name)]
    if target.is_dir():
        places.append((target, None))
    for folder, label in places:
        for entry in os.scandir(folder):
            match = _TEMP.fullmatch(entry.name)
            if match is not None:
                if (label is not None and match["label"] != label) or _alive(int(match["pid"])):
                    continue
            elif label is not None or not entry.name.startswith(TEMP_PREFIX):
                continue
            elif entry.stat(follow_symlinks=False).st_mtime >= started:
                continue  # an unnamed one (from an older sketchpose) made during this run
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(entry.path)


def _exchange(a: Path, b: Path) -> None:
    """Swaps two folders in one step (Linux renameat2 RENAME_EXCHANGE)."""
    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        raise OSError(errno.ENOSYS, "renameat2 is not available", str(b))
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) != 0:
        code = ctypes.get_errno()
        raise OSError(code, os.strerror(code), str(b))


def _swappable(target: Path, owns: Callable[[str], bool]) -> bool:
    """Whether ``target`` can be replaced as a whole: it holds nothing but a set of
    files that ``owns`` claims and temporaries, it is no mount point, and no one is
    inside it (this process's working folder would be swapped away with it)."""
    if not target.is_dir():
        return True
    cwd = Path.cwd()
    if target == cwd or target in cwd.parents or os.path.ismount(target):
        return False
    return all(
        e.name.startswith(TEMP_PREFIX) or (owns(e.name) and not e.is_dir(follow_symlinks=False))
        for e in os.scandir(target)
    )


def _switch_one_by_one(fresh: Path, target: Path, owns: Callable[[str], bool]) -> None:
    """The set's files moved over ``target``'s one at a time, and the owned files that the
    new set lacks removed; on an error the old files are put back. A kill in the middle
    can leave a mixed set, which the next run replaces."""
    if fresh.parent != target:  # move the files onto target's file system first
        staged = _make_temp_dir(target, "set", None)
        for entry in os.scandir(fresh):
            shutil.copy2(entry.path, staged / entry.name)
        fresh = staged
    old = _make_temp_dir(target, "old", None)
    new_names = {e.name for e in os.scandir(fresh)}
    stale = [e.name for e in os.scandir(target) if e.name not in new_names and owns(e.name)]
    moved: list[str] = []
    try:
        for name in [*new_names, *stale]:
            with contextlib.suppress(FileNotFoundError):
                os.replace(target / name, old / name)
                moved.append(name)
            if name in new_names:
                os.replace(fresh / name, target / name)
    except BaseException:
        for name in new_names - set(os.listdir(fresh)):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(target / name)
        for name in moved:  # (if this fails, the old files stay in `old` for the next run)
            os.replace(old / name, target / name)
        os.rmdir(old)
        raise
    finally:
        shutil.rmtree(fresh, ignore_errors=True)
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def atomic_folder(path: StrPath, owns: Callable[[str], bool]) -> Iterator[Path]:
    """Yields an empty folder for the block to fill with a set of files; when the block
    succeeds the set replaces the folder ``path`` (made if missing) in one step: a reader
    of ``path`` sees the old set or the new one, whole. When it fails, ``path`` is left
    as it was.

    ``owns(name)`` says which names in ``path`` belong to a set (old sets' files that the
    new one lacks go with the old set). The swap needs a folder that holds nothing else
    and a file system that can exchange two folders (Linux: ext4, XFS, Btrfs, tmpfs and
    others); otherwise the files are switched one by one, put back on an error, and
    anything else in the folder is kept. Leftovers of killed runs are removed first.
    """
    started = time.time()
    target = Path(os.path.abspath(os.path.realpath(os.fspath(path))))
    if target.exists() and not target.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale(target, started)
    swap = _swappable(target, owns)
    if swap:
        fresh = _make_temp_dir(target.parent, target.name, target if target.is_dir() else None)
    else:
        fresh = _make_temp_dir(target, "set", None)
    try:
        yield fresh
        for entry in os.scandir(fresh):  # on disk before the switch, for a power cut
            _fsync(Path(entry.path))
        if not swap:
            _switch_one_by_one(fresh, target, owns)
        elif not target.exists():
            os.rename(fresh, target)
        else:
            try:
                _exchange(fresh, target)  # fresh now holds the old set, removed below
            except OSError as e:
                if e.errno not in _NO_SWAP:
                    raise
                _switch_one_by_one(fresh, target, owns)
        _fsync(target.parent)
    finally:
        shutil.rmtree(fresh, ignore_errors=True)
