"""``POST /api/reference``: a second pose the page compares with its own (a saved session,
a pose file, or a BVH clip's frame), read by :mod:`sketchpose.compare` and sent back as
joint names, local rotations and world positions."""

from __future__ import annotations

from pathlib import Path
from typing import Any, BinaryIO

from ..compare.bvh_frame import pose_of_frame
from ..compare.read import pose_of_json
from .actors import ActorStore, read_upload
from .errors import ApiError


def read_reference(
    actors: ActorStore, name: str, file: BinaryIO, actor: str, frame: int | None, rig_sha256: str | None
) -> dict[str, Any]:
    """The reference in the upload ``file`` called ``name``: a ``.bvh`` at ``frame``, or a
    JSON file of the actor ``actor`` (a session posed on a rig names it by ``rig_sha256``)."""
    name = Path(name).name
    if name.lower().endswith(".bvh"):
        if frame is None:
            raise ApiError(400, "InvalidReference", "frame", f"{name}: a BVH clip needs the frame to compare")
        pose = pose_of_frame(f"{name}:{frame}", read_upload(name, file), frame)
    else:
        pose = pose_of_json(name, file.read(), actors.get(actor), rig_sha256)
    return {
        "source": pose.source,
        "names": pose.names,
        "parents": pose.parents,
        "local_rotations": pose.local_rotations.tolist(),
        "positions": pose.positions.tolist(),
    }
