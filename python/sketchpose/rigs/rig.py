"""``Rig``: a skeleton as a file describes it (BVH or glTF), before it becomes an actor."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _native

FloatArray = npt.NDArray[np.float64]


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
