"""From the detector's landmarks to the actor's joints: request-ready marks.

The landmarks are not the joints. Each joint's mark is derived from them with the offsets
of ``docs/conventions.md`` (*Marks from a photo*): in the detected torso's own frame, from
the actor's rest proportions and the detector's calibrated ones. A landmark below the
confidence threshold, or outside the image, is left out, never guessed, and so is every
mark derived from it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..actors.face import FACE_SITES as SITE_POSITIONS
from ..actors.face import mirrored_site
from ..errors import InputError
from .landmarker import LANDMARKS

if TYPE_CHECKING:
    from ..actor import Actor

__all__ = [
    "CONFIDENCE_THRESHOLD",
    "FACE_SITES",
    "HIP_HALF_WIDTH",
    "SHOULDER_HALF_WIDTH",
    "Mark",
    "Marks",
    "Target",
    "marks_from_landmarks",
    "with_face_sites",
]

CONFIDENCE_THRESHOLD = 0.5
"""A landmark whose confidence (the smaller of MediaPipe's visibility and presence) is
below this is left out (MediaPipe's own drawing threshold)."""

SHOULDER_HALF_WIDTH = 0.33
"""The detector's shoulder landmarks' half-distance over its torso length (mid-shoulder to
mid-hip), from its world landmarks: 0.303 on the COCO skier, 0.359 on the astronaut."""

HIP_HALF_WIDTH = 0.231
"""The detector's hip landmarks' half-distance over its torso length (the COCO skier; the
astronaut's hips are out of the picture)."""

FACE_SITES: Mapping[str, tuple[int, tuple[float, float, float]]] = {
    name: (landmark, SITE_POSITIONS[name])
    for name, landmark in (("Nose", 0), ("LeftEye", 2), ("RightEye", 5), ("LeftEar", 7), ("RightEar", 8))
}
"""Face sites: the landmark index and the rest position relative to the mid-shoulder
joint, in torso lengths (``actors/face.py``)."""

_L_SHOULDER, _R_SHOULDER, _L_HIP, _R_HIP = 11, 12, 23, 24
_LIMBS = (  # (via joint, landmark), (target joint, landmark)
    (("LeftForeArm", 13), ("LeftHand", 15)),
    (("RightForeArm", 14), ("RightHand", 16)),
    (("LeftLeg", 25), ("LeftFoot", 27)),
    (("RightLeg", 26), ("RightFoot", 28)),
)
_SHOULDER_LINE = ("Neck", "LeftArm", "RightArm")
_HIP_LINE = ("Hips", "LeftUpLeg", "RightUpLeg")
_MIN_ORIENT = 5  # the orientation's least number of marks


@dataclass(frozen=True, slots=True)
class Mark:
    """A joint's mark: pixels (x right, y down) and the detector's confidence in [0, 1]."""

    joint: str
    xy: tuple[float, float]
    confidence: float

    def to_json(self) -> dict[str, Any]:
        return {"joint": self.joint, "xy": [round(self.xy[0], 2), round(self.xy[1], 2)]}


@dataclass(frozen=True, slots=True)
class Target(Mark):
    """A limb's end-effector mark with the marks on its way (elbow, knee)."""

    via: tuple[Mark, ...] = ()

    def to_json(self) -> dict[str, Any]:
        return {**Mark.to_json(self), "via": [v.to_json() for v in self.via]}


@dataclass(frozen=True)
class Marks:
    """The marks of one detected person: ``orient`` (torso, and face sites when the torso
    gives fewer than five) and limb ``targets``, in an image of ``width`` x ``height``.

    ``person`` is 1 for the largest of the ``people`` found; ``face_sites`` says whether
    the orientation uses the face (the actor then needs face-site joints: see
    ``with_face_sites``); otherwise ``face`` holds the face sites found, which the head
    turns to meet (the request's ``face``); ``notes`` says what was left out and why.
    """

    width: int
    height: int
    orient: tuple[Mark, ...]
    targets: tuple[Target, ...]
    person: int = 1
    people: int = 1
    face_sites: bool = False
    notes: tuple[str, ...] = field(default=())
    face: tuple[Mark, ...] = ()

    def confidences(self) -> dict[str, float]:
        """Each marked joint's confidence (joints are distinct across orient, targets and via)."""
        marks: list[Mark] = [
            *self.orient,
            *self.targets,
            *(v for t in self.targets for v in t.via),
            *self.face,
        ]
        return {m.joint: round(m.confidence, 4) for m in marks}

    def mirrored(self, actor: Actor | None = None) -> Marks:
        """The other labelling: every left mark named right and every right one left, as a
        back view is seen (``actor``, the default actor unless given, names the joints)."""
        from ..actor import Actor

        names = joint_names(actor or Actor.default())
        ours = {j: n for n, j in names.items()}

        def other(joint: str) -> str:
            n = ours.get(joint, "")
            for a, b in (("Left", "Right"), ("Right", "Left")):
                if n.startswith(a) and b + n[len(a) :] in names:
                    return names[b + n[len(a) :]]
            return joint

        def swap(m: Mark) -> Mark:
            return Mark(other(m.joint), m.xy, m.confidence)

        def swap_site(m: Mark) -> Mark:
            return Mark(mirrored_site(m.joint), m.xy, m.confidence)

        orient = tuple(swap(m) for m in self.orient)
        targets = tuple(
            Target(other(t.joint), t.xy, t.confidence, tuple(swap(v) for v in t.via)) for t in self.targets
        )
        return Marks(
            self.width, self.height, orient, targets, self.person, self.people, self.face_sites,
            (*self.notes, "left and right swapped (the mirrored labelling)"),
            tuple(swap_site(m) for m in self.face),
        )  # fmt: skip

    def document(self, image_path: str | None = None) -> dict[str, Any]:
        """What ``sketchpose detect`` writes (and ``POST /api/detect`` answers): the request,
        each mark's confidence, the person picked and how many were found, the face sites,
        the notes, and the request of the mirrored labelling."""
        return {
            "request": self.request(image_path=image_path),
            "confidence": self.confidences(),
            "person": self.person,
            "people": self.people,
            "face_sites": self.face_sites,
            "notes": list(self.notes),
            "mirrored": self.mirrored().request(image_path=image_path),
        }

    def request(
        self, actor: str = "default", image_path: str | None = None, proportions: str | None = "stretch"
    ) -> dict[str, Any]:
        """A version-1 request (``docs/request-v1.md``) with these marks. A photo is of a
        person, not a drawing: its limbs keep the actor's bones, lengthened where they fall
        short (``"stretch"``), instead of being flattened into the picture plane (the
        weak-perspective default, ``"drawing"``); ``None`` leaves it to the request's reader."""
        image: dict[str, Any] = {"width": self.width, "height": self.height}
        if image_path is not None:
            image["path"] = image_path
        return (
            {
                "version": 1,
                "actor": actor,
                "image": image,
                "camera": {"model": "weak-perspective"},
                "orient": [m.to_json() for m in self.orient],
                "targets": [t.to_json() for t in self.targets],
            }
            | ({} if proportions is None else {"proportions": proportions})
            | ({"face": [m.to_json() for m in self.face]} if self.face else {})
        )


_ROLE_OF = {
    "Hips": "pelvis", "Neck": "neck", "LeftArm": "l_shoulder", "RightArm": "r_shoulder",
    "LeftForeArm": "l_elbow", "RightForeArm": "r_elbow", "LeftHand": "l_wrist", "RightHand": "r_wrist",
    "LeftUpLeg": "l_hip", "RightUpLeg": "r_hip", "LeftLeg": "l_knee", "RightLeg": "r_knee",
    "LeftFoot": "l_ankle", "RightFoot": "r_ankle",
}  # fmt: skip
"""The default actor's joints that marks name, and the rig role of each (``rigs/roles.py``)."""


def joint_names(actor: Actor) -> dict[str, str]:
    """The actor's joint for each default-actor joint that marks name: the same name, else
    the joint of that role in a rig file (of several, the one nearest the root). The six
    torso joints are required; a limb joint the actor lacks goes unmarked."""
    if all(n in actor.names for n in _ROLE_OF):
        return {n: n for n in _ROLE_OF}
    roles = actor.binding.roles if actor.binding is not None else {}

    def depth(joint: str) -> int:
        i: int | None = actor.index(joint)
        n = 0
        while i is not None:
            i, n = actor.parents[i], n + 1
        return n

    by_role: dict[str, str] = {}
    for joint, role in roles.items():
        if joint in actor.names and (role not in by_role or depth(joint) < depth(by_role[role])):
            by_role[role] = joint
    names = {
        n: n if n in actor.names else by_role[r]
        for n, r in _ROLE_OF.items()
        if n in actor.names or r in by_role
    }
    missing = [n for n in (*_SHOULDER_LINE, *_HIP_LINE) if n not in names]
    if missing:  # a limb joint it lacks only goes unmarked
        raise InputError(
            "actor",
            f"{actor.name} has no joint for {', '.join(missing)} (by name or by rig role); "
            "name them with --roles in sketchpose actor, or mark the photo by hand",
        )
    return names


def _rest(actor: Actor, names: Mapping[str, str]) -> dict[str, npt.NDArray[np.float64]]:
    rest = actor.rest_positions()
    return {n: rest[actor.index(j)] for n, j in names.items()}


def marks_from_landmarks(
    xy: npt.ArrayLike,
    confidence: npt.ArrayLike,
    width: int,
    height: int,
    actor: Actor,
    threshold: float = CONFIDENCE_THRESHOLD,
) -> Marks:
    """The marks of one person from its 33 landmarks ``xy`` (pixels) and ``confidence``.

    Torso marks, in the detected torso frame (``U``: mid-hip to mid-shoulder; ``S``, ``H``:
    half the right-to-left shoulder and hip vectors): a shoulder-line joint ``J`` at
    ``ms + (x_J / (c_s T)) S + ((y_J - y_s) / T) U``, a hip-line joint at
    ``mh + (x_J / (c_h T)) H + ((y_J - y_h) / T) U``, where ``x_J, y_J`` are the joint's
    rest position across and up from the middle of its line, ``T`` the actor's rest torso
    length and ``c_s, c_h`` the detector's half-widths (``SHOULDER_HALF_WIDTH``,
    ``HIP_HALF_WIDTH``). Without both hips, ``U`` is perpendicular to the shoulders,
    towards the nose, of length ``|S| / c_s``.
    """
    p = np.asarray(xy, float).reshape(33, 2)
    c = np.asarray(confidence, float).reshape(33)
    inside = (p[:, 0] >= 0) & (p[:, 0] <= width) & (p[:, 1] >= 0) & (p[:, 1] <= height)
    ok = inside & (c >= threshold)
    notes: list[str] = []
    left_out = [LANDMARKS[i] for i in range(33) if not ok[i] and i <= 28]
    if left_out:
        notes.append(f"left out (confidence < {threshold:g} or outside the image): {', '.join(left_out)}")

    names_of = joint_names(actor)
    rest = _rest(actor, names_of)
    y_s = (rest["LeftArm"][1] + rest["RightArm"][1]) / 2
    y_h = (rest["LeftUpLeg"][1] + rest["RightUpLeg"][1]) / 2
    x_s = (rest["LeftArm"][0] + rest["RightArm"][0]) / 2
    x_h = (rest["LeftUpLeg"][0] + rest["RightUpLeg"][0]) / 2
    torso = y_s - y_h

    shoulders = bool(ok[_L_SHOULDER] and ok[_R_SHOULDER])
    hips = bool(ok[_L_HIP] and ok[_R_HIP])
    ms, mh = (p[_L_SHOULDER] + p[_R_SHOULDER]) / 2, (p[_L_HIP] + p[_R_HIP]) / 2
    s_half, h_half = (p[_L_SHOULDER] - p[_R_SHOULDER]) / 2, (p[_L_HIP] - p[_R_HIP]) / 2
    up: npt.NDArray[np.float64] | None = None
    up_conf = 0.0
    if shoulders and hips:
        up, up_conf = ms - mh, float(min(c[[_L_SHOULDER, _R_SHOULDER, _L_HIP, _R_HIP]]))
    elif shoulders:
        up = np.array([s_half[1], -s_half[0]]) / SHOULDER_HALF_WIDTH  # |S| / c_s, turned -90 degrees
        if ok[0] and up @ (p[0] - ms) < 0:  # the head is above the shoulders
            up = -up
        up_conf = float(min(c[[_L_SHOULDER, _R_SHOULDER]]))
        notes.append("no hips: the torso's up is taken perpendicular to the shoulders, towards the head")

    orient: list[Mark] = []
    for names, present, middle, half, width_ratio, x0, y0, conf in (
        (_SHOULDER_LINE, shoulders, ms, s_half, SHOULDER_HALF_WIDTH, x_s, y_s, up_conf),
        (_HIP_LINE, hips and up is not None, mh, h_half, HIP_HALF_WIDTH, x_h, y_h, up_conf),
    ):
        if not present or up is None:
            continue
        for name in names:
            across = (rest[name][0] - x0) / (width_ratio * torso)
            along = (rest[name][1] - y0) / torso
            point = middle + across * half + along * up
            orient.append(Mark(names_of[name], (float(point[0]), float(point[1])), conf))
    orient = [m for m in orient if 0 <= m.xy[0] <= width and 0 <= m.xy[1] <= height]

    face = False
    sites = [
        Mark(n, (float(p[i, 0]), float(p[i, 1])), float(c[i])) for n, (i, _) in FACE_SITES.items() if ok[i]
    ]
    if len(orient) < _MIN_ORIENT and orient and len(orient) + len(sites) >= _MIN_ORIENT:
        orient.extend(sites)
        face = True
        notes.append(f"{len(orient) - len(sites)} torso marks: the face sites are used as rigid points")

    if len(orient) < _MIN_ORIENT:
        found = ", ".join(m.joint for m in orient) or "none"
        notes.append(f"{len(orient)} orientation marks ({found}): posing needs 5; add torso marks by hand")
    targets: list[Target] = []
    for (via_joint, via_i), (end_joint, end_i) in _LIMBS:
        if via_joint not in names_of:
            continue
        via = Mark(names_of[via_joint], (float(p[via_i, 0]), float(p[via_i, 1])), float(c[via_i]))
        if ok[end_i] and end_joint in names_of:
            end = (float(p[end_i, 0]), float(p[end_i, 1]))
            targets.append(Target(names_of[end_joint], end, float(c[end_i]), (via,) if ok[via_i] else ()))
        elif ok[via_i]:
            targets.append(Target(via.joint, via.xy, via.confidence))
    # Sites that do not stand in for torso marks turn the head (two or more: one leaves
    # its turn about the line to the mark free).
    turn = () if face or len(sites) < 2 else tuple(sites)
    return Marks(width, height, tuple(orient), tuple(targets), face_sites=face, notes=tuple(notes), face=turn)


def with_face_sites(actor: Actor) -> Actor:
    """``actor`` with the face sites it lacks as massless fixed joints under its neck (so
    rigid with the torso: the head held in line with it), for an upper-body photo whose
    face stands in for torso marks (``Actor.with_face_sites``)."""
    return actor.with_face_sites(on="neck")
