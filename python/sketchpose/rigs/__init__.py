"""Rigs from files: BVH and glTF/GLB actors, their roles, and poses written back.

``rig_joints(path)`` reads a ``.bvh``, ``.glb`` or ``.gltf`` file into actor joints and
a ``RigBinding`` that remembers the file (``Actor.load`` makes the actor, whose
``binding`` it is), so that ``export`` can write a pose in the same hierarchy, channel
layout, axes and units.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from ..errors import RigError
from .actor_from_rig import UNITS, RigBinding, detect_unit, frame_placement, rig_actor_joints
from .load import RIG_EXTENSIONS, is_rig_path, read_rig
from .rig import Rig
from .roles import ROLES, assign_roles, read_mapping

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
    "read_mapping",
    "read_rig",
    "rig_joints",
]


def rig_joints(
    path: str | os.PathLike[str],
    *,
    unit: str | None = None,
    roles: Mapping[str, str] | str | os.PathLike[str] | None = None,
) -> tuple[list[dict[str, Any]], RigBinding]:
    """The actor joints of a rig file and their binding to it; ``roles`` is a name -> role
    mapping or a JSON file of one. ``Actor.load`` builds the actor from them."""
    mapping = read_mapping(roles) if isinstance(roles, (str, os.PathLike)) else roles
    return rig_actor_joints(read_rig(path), unit=unit, mapping=mapping)
