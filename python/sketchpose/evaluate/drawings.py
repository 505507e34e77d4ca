"""Annotated drawings in the AnimatedDrawings layout: a folder per character with
``char_cfg.yaml`` (width, height, and 16 named joints in pixels of ``texture.png``).

The mapping onto our joints is the bundled demo's (``python/sketchpose/data/char4``): the
drawing's ``hip`` is our ``Hips``, its ``torso`` (where the shoulders meet) our ``Neck``,
its shoulders and hips our ``*Arm`` and ``*UpLeg``, hands and feet the targets with the
elbows and knees as via marks. Its ``neck`` (the middle of a head often drawn far above
the shoulders) and ``root`` (the hip again) are left out.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError

__all__ = ["JOINTS", "LIMBS", "ORIENT", "Character", "characters", "read_char_cfg"]

ORIENT = {
    "hip": "Hips",
    "torso": "Neck",
    "right_shoulder": "RightArm",
    "left_shoulder": "LeftArm",
    "right_hip": "RightUpLeg",
    "left_hip": "LeftUpLeg",
}
LIMBS = (  # (target, via) per limb: the drawing's joint and ours
    (("right_hand", "RightHand"), ("right_elbow", "RightForeArm")),
    (("left_hand", "LeftHand"), ("left_elbow", "LeftForeArm")),
    (("right_foot", "RightFoot"), ("right_knee", "RightLeg")),
    (("left_foot", "LeftFoot"), ("left_knee", "LeftLeg")),
)
JOINTS = {**{ours: theirs for theirs, ours in ORIENT.items()}, **{o: t for pair in LIMBS for t, o in pair}}
"""Our joint name to the drawing's, for the 14 joints compared."""


def read_char_cfg(path: Path) -> tuple[int, int, dict[str, tuple[int, int]]]:
    """Width, height and joint pixels of a ``char_cfg.yaml`` (its fixed layout: ``width:``,
    ``height:`` and a ``skeleton:`` list of ``loc: [x, y]`` and ``name:``)."""
    text = path.read_text()
    size = {k: int(v) for k, v in re.findall(r"^(width|height):\s*(\d+)\s*$", text, re.M)}
    joints = {
        name: (int(x), int(y))
        for x, y, name in re.findall(
            r"- loc:\s*\n\s*-\s*(-?\d+)\s*\n\s*-\s*(-?\d+)\s*\n\s*name:\s*(\w+)", text
        )
    }
    if "width" not in size or "height" not in size:
        raise InputError("dataset", f"{path} has no width: and height: lines")
    return size["width"], size["height"], joints


@dataclass(frozen=True, slots=True)
class Character:
    """One annotated drawing: its ``name`` (the folder's), ``image`` (``texture.png``) and
    the annotated ``joints`` that have one of ours (our name to pixels)."""

    name: str
    image: Path
    joints: dict[str, tuple[float, float]]


def characters(dataset: Path) -> list[Character]:
    """The characters in ``dataset``: the folder itself when it holds a ``char_cfg.yaml``,
    else each of its subfolders that does, by name. Raises ``InputError`` (``dataset``)."""
    if not dataset.is_dir():
        raise InputError("dataset", f"{dataset} is not a folder")
    folders = [dataset] if (dataset / "char_cfg.yaml").is_file() else sorted(
        p for p in dataset.iterdir() if (p / "char_cfg.yaml").is_file()
    )  # fmt: skip
    if not folders:
        raise InputError("dataset", f"{dataset} has no char_cfg.yaml, nor subfolders with one")
    out = []
    for folder in folders:
        image = folder / "texture.png"
        if not image.is_file():
            raise InputError("dataset", f"{folder} has a char_cfg.yaml but no texture.png")
        _, _, joints = read_char_cfg(folder / "char_cfg.yaml")
        ours = {o: (float(joints[t][0]), float(joints[t][1])) for o, t in JOINTS.items() if t in joints}
        out.append(Character(folder.name, image, ours))
    return out
