"""Rigs from files: BVH and glTF/GLB actors, their roles, and poses written back.

``load_actor(path)`` reads a ``.bvh``, ``.glb`` or ``.gltf`` file into an ``Actor``
whose ``rig`` attribute remembers the file, so that ``export`` can write a pose in the
same hierarchy, channel layout, axes and units.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError, RigError
from .actor_from_rig import UNITS, RigBinding, detect_unit, frame_placement, rig_actor_joints
from .load import RIG_EXTENSIONS, is_rig_path, read_rig
from .rig import Rig
from .roles import ROLES, assign_roles, read_mapping

if TYPE_CHECKING:
    from ..api import Actor

__all__ = [
    "RIG_EXTENSIONS",
    "ROLES",
    "UNITS",
    "Rig",
    "RigBinding",
    "RigError",
    "assign_roles",
    "detect_unit",
    "frame_placement",
    "is_rig_path",
    "load_actor",
    "read_mapping",
    "read_rig",
]


def load_actor(
    path: str | os.PathLike[str],
    *,
    unit: str | None = None,
    roles: Mapping[str, str] | str | os.PathLike[str] | None = None,
) -> Actor:
    """The actor of a rig file; ``roles`` is a name -> role mapping or a JSON file of one."""
    from ..api import Actor

    mapping = read_mapping(roles) if isinstance(roles, (str, os.PathLike)) else roles
    rig = read_rig(path)
    joints, binding = rig_actor_joints(rig, unit=unit, mapping=mapping)
    try:
        actor = Actor(joints, name=Path(path).stem)
    except InputError as e:
        raise RigError(f"{path}: {e.problem}") from None
    actor.rig = binding
    return actor
