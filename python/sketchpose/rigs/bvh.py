"""BVH (Biovision hierarchy) files: a small strict reader and a writer.

A maintained parser did not fit: PyPI's ``bvh`` (2017) returns strings and checks
nothing, and ``bvhio`` builds its own transform objects on PyGLM and does not keep the
file's exact channel layout. This reader keeps the hierarchy, offsets, channel order and
motion exactly as written (so a file can be written back with the same layout) and
refuses, with the line number, anything it does not understand: truncated files, wrong
channel counts, NaN or infinite numbers, more values than the header asks for, or counts
too large for the file.

Rotation channels compose in the order written: ``Zrotation Xrotation Yrotation`` is
``Rz * Rx * Ry`` (intrinsic, angles in degrees). Position channels give the joint's
position in its parent frame (they replace its ``OFFSET``), as Blender and three.js read
them.
"""

from __future__ import annotations

import itertools
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from ..errors import RigError
from .rig import MAX_DEPTH, MAX_JOINTS, MAX_NAME_CHARS, read_rig_file

__all__ = ["Bvh", "BvhJoint", "format_bvh", "parse_bvh", "read_bvh"]

FloatArray = npt.NDArray[np.float64]

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
MAX_OFFSET = 1e6
"""The largest offset coordinate a rig may have, in file units (1 km in millimetres):
beyond it the rest pose's sums overflow long before they mean anything."""


@dataclass
class BvhJoint:
    name: str
    parent: int | None
    offset: FloatArray
    channels: tuple[str, ...]
    end_site: FloatArray | None = None

    @property
    def rotation_order(self) -> str:
        """The rotation channels' axes in file order, e.g. ``"ZXY"`` (empty when none)."""
        return "".join(c[0] for c in self.channels if c in ROTATION_CHANNELS)


@dataclass
class Bvh:
    """A parsed file: ``motion`` has one row per frame, the channels in file order."""

    joints: list[BvhJoint]
    frame_time: float
    motion: FloatArray

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]

    def channel_slices(self) -> list[slice]:
        """Each joint's columns of ``motion``."""
        out, start = [], 0
        for j in self.joints:
            out.append(slice(start, start + len(j.channels)))
            start += len(j.channels)
        return out

    def frame(self, k: int) -> tuple[FloatArray, FloatArray]:
        """Frame ``k`` as each joint's translation in its parent frame ``(n, 3)`` (file
        units; the offset unless position channels replace it) and local rotation
        ``(n, 4)`` ``[x, y, z, w]``."""
        row = self.motion[k]
        translations = np.array([j.offset for j in self.joints], dtype=np.float64)
        rotations = np.tile([0.0, 0.0, 0.0, 1.0], (len(self.joints), 1))
        for i, (j, cols) in enumerate(zip(self.joints, self.channel_slices(), strict=True)):
            values = dict(zip(j.channels, row[cols], strict=True))
            if any(c in values for c in POSITION_CHANNELS):
                translations[i] = [values.get(c, j.offset[a]) for a, c in enumerate(POSITION_CHANNELS)]
            if j.rotation_order:
                angles = [values[f"{axis}rotation"] for axis in j.rotation_order]
                rotations[i] = Rotation.from_euler(j.rotation_order, angles, degrees=True).as_quat()
        return translations, rotations

    def with_frame(self, translations: FloatArray, rotations: FloatArray) -> Bvh:
        """A one-frame copy of this file posed by ``translations`` and ``rotations`` (as
        ``frame`` returns them), written in this file's channel layout."""
        row: list[float] = []
        for i, j in enumerate(self.joints):
            with warnings.catch_warnings():  # at gimbal lock the angles still give the rotation
                warnings.simplefilter("ignore", UserWarning)
                euler = (
                    Rotation.from_quat(rotations[i]).as_euler(j.rotation_order, degrees=True)
                    if j.rotation_order
                    else []
                )
            angle = dict(zip(j.rotation_order, euler, strict=True))
            for c in j.channels:
                row.append(
                    float(translations[i]["XYZ".index(c[0])])
                    if c in POSITION_CHANNELS
                    else float(angle[c[0]])
                )
        return Bvh(self.joints, self.frame_time, np.array([row], dtype=np.float64))


def _short(token: str) -> str:
    """A token as an error message quotes it: a huge one cut short."""
    return token if len(token) <= 40 else f"{token[:40]}..."


class _Tokens:
    """Whitespace-separated tokens with their line numbers, read a line at a time, so that
    a long clip is never held as one list of tokens."""

    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self._lines = enumerate(text.splitlines(), 1)
        self._left: list[str] = []  # the current line's tokens not taken yet, last first
        self.line = 1

    def fail(self, problem: str, line: int | None = None) -> RigError:
        return RigError(f"{self.source}: line {self.line if line is None else line}: {problem}")

    def _fill(self) -> bool:
        """Whether a token is left, moving on to the next line that has one."""
        while not self._left:
            numbered = next(self._lines, None)
            if numbered is None:
                return False
            self.line, text = numbered
            self._left = text.split()[::-1]
        return True

    def next(self, what: str) -> tuple[str, int]:
        if not self._fill():
            raise self.fail(f"the file ends early; expected {what} (truncated?)")
        return self._left.pop(), self.line

    def expect(self, word: str) -> int:
        tok, line = self.next(f"'{word}'")
        if tok != word:
            raise self.fail(f"expected '{word}', got '{_short(tok)}'", line)
        return line

    def number(self, what: str) -> float:
        tok, line = self.next(what)
        return self._float(tok, what, line)

    def _float(self, tok: str, what: str, line: int) -> float:
        try:
            value = float(tok)
        except ValueError:
            raise self.fail(f"{what} must be a number, got '{_short(tok)}'", line) from None
        if not math.isfinite(value):
            raise self.fail(f"{what} must be a finite number, got '{tok}'", line)
        return value

    def integer(self, what: str) -> int:
        tok, line = self.next(what)
        if not tok.isdigit():
            raise self.fail(f"{what} must be a whole number >= 0, got '{_short(tok)}'", line)
        return int(tok)

    def name(self, what: str) -> str:
        tok, line = self.next(what)
        if len(tok) > MAX_NAME_CHARS:
            raise self.fail(
                f"a joint name of {len(tok)} characters; at most {MAX_NAME_CHARS} are supported", line
            )
        return tok

    def rest(self, what: str, count: int) -> tuple[FloatArray, int]:
        """The file's remaining tokens as finite numbers, converted by NumPy a line at a
        time, and how many there are; past ``count`` they are only counted."""
        first = [(self.line, self._left[::-1])] if self._left else []
        self._left = []
        rows: list[FloatArray] = []
        lines: list[int] = []
        taken = 0
        for line, tokens in itertools.chain(first, ((n, text.split()) for n, text in self._lines)):
            if not tokens:
                continue
            self.line = line
            taken += len(tokens)
            if taken > count:
                continue
            try:
                rows.append(np.array(tokens, dtype=np.float64))
            except ValueError:
                for tok in tokens:  # raises for the first that is not a number
                    self._float(tok, what, line)
            lines.append(line)
        values = np.concatenate(rows) if rows else np.empty(0)
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            row = int(np.searchsorted(np.cumsum([len(r) for r in rows]), bad[0], side="right"))
            raise self.fail(f"{what} must be a finite number, got '{values[bad[0]]}'", lines[row])
        return values, taken


def _offset(t: _Tokens, what: str) -> FloatArray:
    """An ``OFFSET`` line's three numbers, each at most ``MAX_OFFSET`` in magnitude."""
    line = t.expect("OFFSET")
    offset = np.array([t.number(f"{what}: OFFSET") for _ in range(3)])
    if np.abs(offset).max() > MAX_OFFSET:
        raise t.fail(
            f"{what}: OFFSET {np.abs(offset).max():g} is beyond the largest supported, {MAX_OFFSET:g}", line
        )
    return offset


def parse_bvh(text: str, source: str = "<bvh>") -> Bvh:
    """Parses BVH text; ``RigError`` naming ``source`` and the line for anything wrong,
    or for a skeleton beyond the bounds in :mod:`.rig` (joints, depth, name length)."""
    t = _Tokens(text, source)
    t.expect("HIERARCHY")
    joints: list[BvhJoint] = []
    used: set[str] = set()
    tok, line = t.next("'ROOT'")
    if tok != "ROOT":
        raise t.fail(f"expected 'ROOT', got '{_short(tok)}'", line)
    stack: list[int | None] = []  # open braces: a joint index, or None for an End Site
    pending: tuple[str, int | None] | None = (t.name("the root's name"), None)
    while True:
        if pending is not None:
            name, parent = pending
            pending = None
            if len(joints) >= MAX_JOINTS:
                raise t.fail(f"more than {MAX_JOINTS} joints; at most {MAX_JOINTS} are supported")
            if len(stack) >= MAX_DEPTH:
                raise t.fail(
                    f"the hierarchy is more than {MAX_DEPTH} joints deep; at most {MAX_DEPTH} are supported"
                )
            if name in used:
                raise t.fail(f"the joint name '{name}' is used twice")
            used.add(name)
            t.expect("{")
            offset = _offset(t, name)
            t.expect("CHANNELS")
            count = t.integer(f"{name}: the channel count")
            if count not in (0, 3, 6):
                raise t.fail(f"{name}: {count} channels; expected 0, 3 or 6")
            channels = tuple(t.next(f"{name}: a channel name")[0] for _ in range(count))
            unknown = [c for c in channels if c not in POSITION_CHANNELS + ROTATION_CHANNELS]
            if unknown or len(set(channels)) != count:
                raise t.fail(
                    f"{name}: bad channels {' '.join(map(_short, channels))} "
                    "(each of X/Y/Z position/rotation once)"
                )
            rotations = [c for c in channels if c in ROTATION_CHANNELS]
            if len(rotations) not in (0, 3):
                raise t.fail(
                    f"{name}: unsupported feature: {len(rotations)} rotation channels (needs 0 or 3)"
                )
            joints.append(BvhJoint(name, parent, offset, channels))
            stack.append(len(joints) - 1)
        tok, line = t.next("'JOINT', 'End Site' or '}'")
        if tok == "}":
            stack.pop()
            if not stack:
                break
        elif tok == "JOINT":
            parent = stack[-1]
            if parent is None:
                raise t.fail("an End Site cannot have joints", line)
            pending = (t.name("a joint name"), parent)
        elif tok == "End":
            t.expect("Site")
            owner = stack[-1]
            if owner is None or joints[owner].end_site is not None:
                raise t.fail("unsupported feature: more than one End Site on a joint, or a nested one", line)
            t.expect("{")
            joints[owner].end_site = _offset(t, f"{joints[owner].name}: End Site")
            t.expect("}")
        elif tok == "ROOT":
            raise t.fail("unsupported feature: more than one ROOT (several skeletons in one file)", line)
        else:
            raise t.fail(f"expected 'JOINT', 'End Site' or '}}', got '{_short(tok)}'", line)
    t.expect("MOTION")
    t.expect("Frames:")
    frames = t.integer("Frames")
    t.expect("Frame")
    t.expect("Time:")
    frame_time = t.number("Frame Time")
    if frame_time <= 0:
        raise t.fail(f"Frame Time must be > 0, got {frame_time:g}")
    width = sum(len(j.channels) for j in joints)
    motion, left = t.rest("a motion value", frames * width)
    if frames * width != left:
        raise t.fail(
            f"the header asks for {frames} frames x {width} channels = {frames * width} values, "
            f"the file has {left} (truncated, or wrong channel counts)"
        )
    return Bvh(joints, frame_time, motion.reshape(frames, width))


def read_bvh(path: str | os.PathLike[str]) -> Bvh:
    """Reads a BVH file; ``RigError`` for a file that cannot be used."""
    p = Path(path)
    data = read_rig_file(p)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise RigError(f"{p}: not a text file (byte {e.start} is not UTF-8)") from None
    return parse_bvh(text, str(p))


def _num(v: float) -> str:
    return repr(float(v)) if v != 0 else "0"


def format_bvh(bvh: Bvh) -> str:
    """The file's text; numbers are written exactly (shortest round-trip decimals)."""
    lines = ["HIERARCHY"]
    children: list[list[int]] = [[] for _ in bvh.joints]
    for i, j in enumerate(bvh.joints):
        if j.parent is not None:
            children[j.parent].append(i)

    # Depth-first with an explicit stack: a long chain must not hit Python's recursion limit.
    stack: list[tuple[int, int, bool]] = [(0, 0, True)]
    while stack:
        i, depth, opening = stack.pop()
        j, pad = bvh.joints[i], "\t" * min(depth, 32)  # a deep chain must not grow the file quadratically
        if not opening:
            if j.end_site is not None:
                offset = " ".join(_num(v) for v in j.end_site)
                lines.extend([f"{pad}\tEnd Site", f"{pad}\t{{", f"{pad}\t\tOFFSET {offset}", f"{pad}\t}}"])
            lines.append(f"{pad}}}")
            continue
        lines.append(f"{pad}{'ROOT' if j.parent is None else 'JOINT'} {j.name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {' '.join(_num(v) for v in j.offset)}")
        lines.append(f"{pad}\tCHANNELS {len(j.channels)} {' '.join(j.channels)}".rstrip())
        stack.append((i, depth, False))
        stack.extend((c, depth + 1, True) for c in reversed(children[i]))
    lines += ["MOTION", f"Frames: {len(bvh.motion)}", f"Frame Time: {_num(bvh.frame_time)}"]
    lines += [" ".join(_num(v) for v in row) for row in bvh.motion]
    return "\n".join(lines) + "\n"
