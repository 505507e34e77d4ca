"""A frame of a BVH clip as a pose of the clip's own skeleton (``Actor.load``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import InputError
from .pose import ComparedPose

if TYPE_CHECKING:
    from ..actor import Actor


def pose_of_frame(source: str, clip: Actor, frame: int) -> ComparedPose:
    """Frame ``frame`` (from 0) of the clip whose actor is ``clip``; ``source`` names it."""
    from ..rigs import frame_placement

    binding = clip.binding
    if binding is None or binding.rig.kind != "bvh":
        raise InputError(source, "only a BVH clip has frames")
    motion = binding.rig.source.motion
    if not 0 <= frame < len(motion):
        raise InputError(
            source, f"frame {frame} is outside the clip's {len(motion)} frames (0 to {len(motion) - 1})"
        )
    local, shift = frame_placement(binding, *binding.rig.source.frame(frame))
    return ComparedPose.of_actor(source, clip, local, shift)
