"""One side of a comparison: a pose as joint names, local rotations and world positions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from ..actor import Actor

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ComparedPose:
    """A pose read for comparison: ``local_rotations[i]`` ``[x, y, z, w]`` of joint
    ``names[i]`` relative to its parent (the root's in the world, as a ``pose.json`` has
    it), ``positions`` ``(n, 3)`` world metres, parents listed before their children;
    ``source`` says where it came from (a file, or ``clip.bvh:12``)."""

    source: str
    names: list[str]
    parents: list[int | None]
    local_rotations: FloatArray
    positions: FloatArray

    @classmethod
    def of_actor(
        cls, source: str, actor: Actor, local_rotations: FloatArray, root_shift: FloatArray | None = None
    ) -> ComparedPose:
        """The pose of ``actor`` with these local rotations (the root's in the world),
        its root moved by ``root_shift`` (metres) from its rest offset."""
        positions, _ = actor.forward(local_rotations, None, root_shift)
        return cls(source, list(actor.names), list(actor.parents), np.asarray(local_rotations), positions)

    def world_rotations(self) -> FloatArray:
        """Each joint's rotation in the world, composed down from the root."""
        from scipy.spatial.transform import Rotation

        world: list[Rotation] = []
        for i, p in enumerate(self.parents):
            local = Rotation.from_quat(self.local_rotations[i])
            world.append(local if p is None else world[p] * local)
        return np.array([r.as_quat() for r in world])
