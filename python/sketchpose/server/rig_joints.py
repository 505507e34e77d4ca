"""A rig's joints for the page's mapping step (``POST /api/rigs/joints``): every joint of an
uploaded rig by the name ``--roles`` uses (a glTF node without a name is ``node<i>``), its
parent and rest position, and the roles the rules find, so that a rig whose roles are
not all found (and which is therefore no actor yet) can be mapped by hand."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, BinaryIO

from ..rigs import read_rig
from ..rigs.actor_from_rig import file_axes
from ..rigs.roles import REQUIRED_ROLES, assign_roles
from .actors import saved_upload

__all__ = ["RigJoints", "read_rig_joints"]


@dataclass(frozen=True, slots=True)
class RigJoints:
    names: list[str]
    parents: list[int | None]
    positions: list[list[float]]
    """Rest positions in the file's own axes and unit (the page stands them upright)."""
    roles: dict[str, str]
    """Joint name -> role, as the rules find them (by name, then by shape)."""
    missing: list[str]
    """The roles an actor needs that the rules do not find."""
    model_from_file: list[float] | None
    """The turn (quaternion x, y, z, w) from the file's axes to the actor's (+Y up, left +X,
    facing +Z), as an actor of these roles would have it; None when the roles found do not
    say (the page then stands the rig up as +Y up)."""

    def to_json(self) -> dict[str, Any]:
        return {
            "names": self.names,
            "parents": self.parents,
            "positions": self.positions,
            "roles": self.roles,
            "missing": self.missing,
            "model_from_file": self.model_from_file,
        }


def read_rig_joints(name: str, file: BinaryIO) -> RigJoints:
    """The joints of the uploaded rig file called ``name``."""
    with saved_upload(name, file) as path:
        rig = read_rig(path)
    n = len(rig)
    positions = rig.rest_positions()[:n]  # without the tips
    found = assign_roles(rig.names, rig.parents, positions=positions)
    axes = file_axes(positions, found)
    return RigJoints(
        names=list(rig.names),
        parents=list(rig.parents),
        positions=positions.tolist(),
        roles={rig.names[j]: r for j, r in sorted(found.items())},
        missing=[r for r in REQUIRED_ROLES if r not in found.values()],
        model_from_file=None if axes is None else axes.as_quat().tolist(),
    )
