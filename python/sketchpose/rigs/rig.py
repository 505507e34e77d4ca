"""``Rig``: a skeleton as a file describes it (BVH or glTF), before it becomes an actor."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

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
        from scipy.spatial.transform import Rotation

        n = len(self)
        world_rot = [Rotation.identity()] * n
        pos = np.zeros((n, 3))
        tips = []
        for j in range(n):
            p = self.parents[j]
            if p is None:
                pos[j] = self.offsets[j]
                world_rot[j] = Rotation.from_quat(self.rest_rotations[j])
            else:
                pos[j] = pos[p] + world_rot[p].apply(self.offsets[j])
                world_rot[j] = world_rot[p] * Rotation.from_quat(self.rest_rotations[j])
            tip = self.tips[j]
            if tip is not None:
                tips.append(pos[j] + world_rot[j].apply(tip))
        return np.vstack([pos, *tips]) if tips else pos
