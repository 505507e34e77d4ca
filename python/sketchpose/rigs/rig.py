"""``Rig``: a skeleton as a file describes it (BVH or glTF), before it becomes an actor."""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _native
from ..errors import RigError

FloatArray = npt.NDArray[np.float64]

# The bounds on a rig file, far above any character's (a Mixamo or CC rig has 50-300
# joints, 10-20 deep, and a few hundred nodes) and low enough that reading one takes
# about a second: each reader checks them before the work they bound.
MAX_RIG_FILE_BYTES = 64 * 1024 * 1024
"""The largest rig file read (BVH, GLB or glTF), checked before reading it."""
MAX_JOINTS = 1000
"""The most joints in a rig (a BVH's joints, a glTF skin's)."""
MAX_DEPTH = 256
"""The most joints on one path from the root."""
MAX_NAME_CHARS = 256
"""The longest joint name."""
MAX_GLTF_NODES = 2048
"""The most nodes in a glTF file, joints or not (pygltflib takes about 1 ms per node)."""


def read_rig_file(path: str | os.PathLike[str]) -> bytes:
    """A rig file's bytes; ``RigError`` for a file that is not a regular one (a FIFO would
    block) or is larger than ``MAX_RIG_FILE_BYTES``, checked before reading it."""
    p = Path(path)
    try:
        # Non-blocking, so that opening a FIFO returns at once (and is refused below).
        with os.fdopen(os.open(p, os.O_RDONLY | os.O_NONBLOCK), "rb") as f:
            info = os.fstat(f.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise RigError(f"{p}: not a regular file")
            if info.st_size > MAX_RIG_FILE_BYTES:
                most = f"{MAX_RIG_FILE_BYTES} ({MAX_RIG_FILE_BYTES >> 20} MiB)"
                raise RigError(f"{p}: {info.st_size} bytes; at most {most} are supported")
            data = f.read(info.st_size + 1)  # one more byte: a file that grew since is seen to
    except OSError as e:
        raise RigError(f"{p}: cannot read: {e.strerror or e}") from None
    if len(data) > info.st_size:
        raise RigError(f"{p}: the file grew while it was read")
    return data


@dataclass
class Rig:
    """Joints in file order (parents first), in the file's own axes and units.

    ``offsets[j]`` is joint ``j``'s rest position in its parent's frame (the root's in the
    file's frame), ``rest_rotations[j]`` its rest rotation relative to its parent
    ``[x, y, z, w]``, ``tips[j]`` an optional point beyond a leaf (a BVH End Site), used
    for the stature. ``source`` is the parsed file (``Bvh``, or a ``GltfSkin``) that the
    exporters write back.
    """

    name: str
    kind: str  # "bvh" | "gltf"
    names: list[str]
    parents: list[int | None]
    offsets: FloatArray
    rest_rotations: FloatArray
    tips: list[FloatArray | None]
    source: Any = None
    path: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.names)

    def rest_positions(self) -> FloatArray:
        """Rest positions in the file's frame (file units), with the tips appended."""
        # Each tip is one more joint, a child of its joint, at rest.
        tips = [(j, t) for j, t in enumerate(self.tips) if t is not None]
        parents = [*self.parents, *(j for j, _ in tips)]
        offsets = np.vstack([self.offsets, *(t for _, t in tips)]) if tips else self.offsets
        identity = np.tile([0.0, 0.0, 0.0, 1.0], (len(tips), 1))
        rotations = np.vstack([self.rest_rotations, identity])
        positions, _ = _native.forward_kinematics(
            parents, np.asarray(offsets, dtype=np.float64), np.asarray(rotations, dtype=np.float64)
        )
        return positions
