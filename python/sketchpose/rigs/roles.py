"""Semantic roles for the joints of any humanoid rig.

A role is what a joint is for the body (``l_elbow``), whatever the rig calls it
(``LeftForeArm``, ``LeftElbow``, ``CC_Base_L_Forearm``, ``mixamorig:LeftForeArm``,
``lowerarm_l``, ``LowerArm.L``). Names give the side and a body-part word; the hierarchy
does the rest, so that Mixamo's ``LeftShoulder`` (a clavicle, above ``LeftArm``) and
3ds Max's ``LeftShoulder`` (a shoulder, above ``LeftElbow``) both come out right:

1. Strip a namespace (``mixamorig:``, anything before ``:``) and the prefixes
   ``CC_Base_``, ``RL_``, ``Bip01_``; find the side from ``Left``/``Right`` at either end,
   ``L``/``R`` or ``l``/``r`` before a capital or ``_``, ``.L``/``.R``, ``_l``/``_r``,
   ``_L_``; what is left, lower case and without trailing digits, is the part word.
2. On each side: the wrist is the highest joint named ``hand``/``wrist``; the elbow its
   nearest ancestor named ``forearm``/``elbow``/``lowerarm``; the shoulder the elbow's
   nearest ancestor named ``arm``/``upperarm``/``shoulder``/``shldr``. Legs alike: ankle
   ``foot``/``ankle``, knee ``leg``/``knee``/``calf``/``shin``/``lowerleg``, hip
   ``upleg``/``upperleg``/``thigh``/``hip``; the toe is a child of the ankle named
   ``toe``/``toebase``. When no end joint hangs below a middle one (an IK foot parented
   to the root, a hand made of palm bones), the highest middle joint is taken and the
   end is its nearest descendant so named, or else its first child. The head is the
   highest joint named ``head``.
3. The chest is the lowest common ancestor of the two shoulders; the pelvis that of the
   two hips and the chest. Joints between the pelvis and the chest are ``spine``, between
   the chest and the head ``neck``, between the chest and a shoulder ``l_clavicle`` /
   ``r_clavicle``.

4. With the rest positions, the limbs' and the head's roles that the names leave out are
   taken from the skeleton's shape (:mod:`.shape_roles`), before step 3.

A mapping file (JSON ``{"joint name": "role", ...}``) overrides any of this: its roles
are taken as given, and the rules fill in only the roles it leaves out. An actor needs
``REQUIRED_ROLES``; the neck is optional.
"""

from __future__ import annotations

import json
import os
import re
from collections import deque
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy.typing as npt

from ..errors import RigError, did_you_mean
from .shape_roles import roles_from_shape

__all__ = [
    "LIMB_ROLES",
    "REQUIRED_ROLES",
    "ROLES",
    "SHARED_ROLES",
    "assign_roles",
    "find_role",
    "parse_mapping",
    "read_mapping",
    "side_and_part",
]

_SIDED = ("clavicle", "shoulder", "elbow", "wrist", "hip", "knee", "ankle", "toe")
LIMB_ROLES = tuple(f"{s}_{p}" for s in "lr" for p in _SIDED)
ROLES = ("pelvis", "spine", "chest", "neck", "head", *LIMB_ROLES)
SHARED_ROLES = ("spine", "neck", "l_clavicle", "r_clavicle")
"""Roles that several consecutive joints may share (they split the role's range)."""
REQUIRED_ROLES = (
    "pelvis",
    "chest",
    "head",
    *(f"{s}_{p}" for s in "lr" for p in ("shoulder", "elbow", "hip", "knee")),
)
"""The roles an actor needs: its torso and four limbs. The neck, spine, clavicles and
toes are optional, and so are wrists and ankles (an IK rig's foot may hang from the
root, not below the knee: the leg is then posed to the knee)."""
_TORSO_FROM_LIMBS = {"pelvis", "chest"}  # found below from the limbs, as for named rigs

_PARTS = {
    "wrist": {"hand", "wrist"},
    "elbow": {"forearm", "elbow", "lowerarm"},
    "shoulder": {"arm", "upperarm", "shoulder", "shldr", "uparm"},
    "ankle": {"foot", "ankle"},
    "knee": {"leg", "knee", "calf", "shin", "lowerleg"},
    "hip": {"upleg", "upperleg", "thigh", "hip"},
    "toe": {"toe", "toebase", "toes"},
}
_PART_WORDS = set().union(*_PARTS.values())
_PREFIXES = re.compile(r"^(?:CC_Base_|RL_|Bip0?1_?|Bip0?1\s)", re.IGNORECASE)
_SIDE_PATTERNS = [
    re.compile(r"^(?P<side>left|right)[_.\s]?(?P<rest>.+)$", re.IGNORECASE),
    re.compile(r"^(?P<rest>.+?)[_.\s]?(?P<side>left|right)$", re.IGNORECASE),
    re.compile(r"^(?P<side>[LRlr])(?:_|\.|\s)(?P<rest>.+)$"),
    re.compile(r"^(?P<side>[LRlr])(?P<rest>[A-Z].*)$"),
    re.compile(r"^(?P<rest>.+?)(?:_|\.|\s)(?P<side>[LRlr])$"),
]


def find_role(roles: Mapping[int, str], role: str) -> int | None:
    """The first joint with ``role``, or ``None``."""
    return next((i for i, r in roles.items() if r == role), None)


def side_and_part(name: str) -> tuple[str | None, str]:
    """``("l" | "r" | None, part word)`` for a joint name, by the rules above."""
    base = _PREFIXES.sub("", name.rsplit(":", 1)[-1])
    side, rest = None, base
    for pattern in _SIDE_PATTERNS:
        m = pattern.match(base)
        if m:
            side, rest = m["side"][0].lower(), m["rest"]
            break
    part = re.sub(r"[\d_.\s]+$", "", rest).lower()
    if side is None and len(part) > 1 and part[0] in "lr" and part[1:] in _PART_WORDS:
        side, part = part[0], part[1:]  # 'lhand', 'rhand' (CMU 3ds Max)
    return side, part


def read_mapping(path: str | os.PathLike[str]) -> dict[str, str]:
    """A user mapping file: a JSON object from joint name to role."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise RigError(f"{p}: cannot read the role mapping: {e.strerror}", "roles") from None
    except UnicodeDecodeError as e:
        raise RigError(f"{p}: the role mapping is not valid JSON: {e}", "roles") from None
    return parse_mapping(text, str(p))


def parse_mapping(text: str, source: str | None = None) -> dict[str, str]:
    """A mapping's JSON text (from the file ``source``, named in the message): an object of
    joint name -> role. The names and roles are checked against a rig by :func:`assign_roles`."""
    where = f"{source}: " if source else ""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise RigError(f"{where}the role mapping is not valid JSON: {e}", "roles") from None
    if not isinstance(data, dict) or not all(isinstance(v, str) for v in data.values()):
        raise RigError(f"{where}the role mapping must be a JSON object of joint name -> role", "roles")
    return data


def assign_roles(
    names: Sequence[str],
    parents: Sequence[int | None],
    mapping: Mapping[str, str] | None = None,
    positions: npt.ArrayLike | None = None,
) -> dict[int, str]:
    """Joint index -> role for a hierarchy (parents first); joints with no role are absent.
    With the rest ``positions``, the roles of the limbs and head that the names do not
    give are taken from the skeleton's shape (:mod:`.shape_roles`)."""
    n = len(names)
    mapping = dict(mapping or {})
    index = {name: i for i, name in enumerate(names)}
    roles: dict[int, str] = {}
    for name, role in mapping.items():
        if name not in index:
            raise RigError(f"{did_you_mean(name, names)} (the mapping names a joint the rig lacks)", "roles")
        if role not in ROLES:
            raise RigError(f"{did_you_mean(role, ROLES, 'role')} for '{name}'", "roles")
        roles[index[name]] = role
    taken = set(roles.values())

    def ancestors(i: int) -> list[int]:
        out, p = [], parents[i]
        while p is not None:
            out.append(p)
            p = parents[p]
        return out

    depth = [0] * n  # parents first, so a parent's depth is known before its children's
    for i in range(n):
        if parents[i] is not None:
            depth[i] = depth[parents[i]] + 1  # type: ignore[index]

    parts = [side_and_part(name) for name in names]

    def named(side: str | None, kind: str, among: Sequence[int]) -> int | None:
        hits = [i for i in among if parts[i][0] == side and parts[i][1] in _PARTS[kind] and i not in roles]
        return min(hits, key=depth.__getitem__) if hits else None

    def nearest(start: int, side: str, kind: str) -> int | None:
        for a in ancestors(start):
            if a not in roles and parts[a][0] == side and parts[a][1] in _PARTS[kind]:
                return a
        return None

    def put(role: str, joint: int | None) -> int | None:
        if joint is not None and role not in taken:
            roles[joint] = role
            taken.add(role)
        return next((i for i, r in roles.items() if r == role), None)

    everyone = range(n)
    children: list[list[int]] = [[] for _ in everyone]
    for c in everyone:
        if parents[c] is not None:
            children[parents[c]].append(c)  # type: ignore[index]

    def below(start: int, side: str, kind: str) -> int | None:
        """The nearest descendant of ``start`` named ``kind`` (breadth first)."""
        queue = deque(children[start])
        while queue:
            j = queue.popleft()
            if j not in roles and parts[j][0] == side and parts[j][1] in _PARTS[kind]:
                return j
            queue.extend(children[j])
        return None

    for s in "lr":
        for end, mid, top in (("wrist", "elbow", "shoulder"), ("ankle", "knee", "hip")):
            e = named(s, end, everyone)
            m = None if e is None else nearest(e, s, mid)
            if m is None:  # no end below a middle joint (IK rigs, hands without a 'hand' joint)
                m = named(s, mid, everyone)
                e = None if m is None else below(m, s, end) or next(iter(children[m]), None)
            t = None if m is None else nearest(m, s, top)
            if e is not None and m is not None:
                put(f"{s}_{end}", e)
            put(f"{s}_{mid}", m)
            put(f"{s}_{top}", t)
        ankle = next((i for i, r in roles.items() if r == f"{s}_ankle"), None)
        if ankle is not None:
            put(f"{s}_toe", named(s, "toe", children[ankle]))
    heads = (i for i in everyone if parts[i] == (None, "head"))
    head = put("head", min(heads, key=depth.__getitem__, default=None))
    if positions is not None and not set(REQUIRED_ROLES) <= taken:
        for j, role in roles_from_shape(parents, positions).items():
            if role not in _TORSO_FROM_LIMBS and j not in roles:
                put(role, j)
        head = find_role(roles, "head")

    def lca(a: int, b: int) -> int:
        up = {a, *ancestors(a)}
        return next(x for x in [b, *ancestors(b)] if x in up)

    def find(role: str) -> int | None:
        return find_role(roles, role)

    shoulders = [find("l_shoulder"), find("r_shoulder")]
    chest = find("chest")
    if chest is None and None not in shoulders:
        chest = put("chest", lca(*shoulders))  # type: ignore[arg-type]
    hips = [find("l_hip"), find("r_hip")]
    pelvis = find("pelvis")
    if pelvis is None and None not in hips:
        tops = [*hips, *([chest] if chest is not None else [])]
        low = tops[0]
        for t in tops[1:]:
            low = lca(low, t)  # type: ignore[arg-type]
        pelvis = put("pelvis", low)

    def between(top: int | None, bottom: int | None, role: str) -> None:
        if top is None or bottom is None or role in taken:
            return
        path = ancestors(bottom)
        if top not in path:
            return
        for j in path[: path.index(top)]:
            roles.setdefault(j, role)

    between(pelvis, chest, "spine")
    between(chest, head, "neck")
    for s, sh in zip("lr", shoulders, strict=True):
        between(chest, sh, f"{s}_clavicle")
    return roles
