"""A small humanoid BVH whose joint names map to every role, for tests that need an
actor rather than a bare hierarchy; and the same body seated and without names, whose
roles neither the names nor the shape give (a rig to map by hand)."""

from __future__ import annotations

__all__ = ["HUMANOID", "SEATED", "humanoid_bvh", "unnamed", "z_up"]

_ROOT_CHANNELS = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"

HUMANOID = {  # joint: (parent, offset in cm), parents first
    "Hips": (None, (0, 95, 0)),
    "LeftUpLeg": ("Hips", (9, -5, 0)),
    "LeftLeg": ("LeftUpLeg", (0, -43, 0)),
    "LeftFoot": ("LeftLeg", (0, -42, 0)),
    "RightUpLeg": ("Hips", (-9, -5, 0)),
    "RightLeg": ("RightUpLeg", (0, -43, 0)),
    "RightFoot": ("RightLeg", (0, -42, 0)),
    "Spine": ("Hips", (0, 15, 0)),
    "Chest": ("Spine", (0, 25, 0)),
    "Neck": ("Chest", (0, 15, 0)),
    "Head": ("Neck", (0, 10, 0)),
    "LeftArm": ("Chest", (17, 10, 0)),
    "LeftForeArm": ("LeftArm", (30, 0, 0)),
    "LeftHand": ("LeftForeArm", (25, 0, 0)),
    "RightArm": ("Chest", (-17, 10, 0)),
    "RightForeArm": ("RightArm", (-30, 0, 0)),
    "RightHand": ("RightForeArm", (-25, 0, 0)),
}


SEATED = {
    **HUMANOID,
    # The legs straight out in front (+Z): no leg hangs below the pelvis for the shape rules.
    **{f"{s}Leg": (f"{s}UpLeg", (0, 0, 43)) for s in ("Left", "Right")},
    **{f"{s}Foot": (f"{s}Leg", (0, 0, 42)) for s in ("Left", "Right")},
}


def unnamed(joints: dict) -> tuple[dict, dict[str, str]]:
    """``joints`` with each renamed ``j<i>`` in order (no side, no body word), and the new
    name of each old one."""
    names = {name: f"j{i}" for i, name in enumerate(joints)}
    renamed = {names[n]: (None if p is None else names[p], o) for n, (p, o) in joints.items()}
    return renamed, names


def z_up(joints: dict) -> dict:
    """``joints`` turned a quarter about +X, as a Z-up tool writes them: up (+Y) becomes +Z,
    the front (+Z) -Y, the left (+X) kept."""
    return {n: (p, (o[0], -o[2], o[1])) for n, (p, o) in joints.items()}


def humanoid_bvh(frames: int = 1, joints: dict | None = None) -> str:
    """A BVH of ``joints`` (the 17-joint humanoid, whose names map to every role, by
    default) with ``frames`` frames."""
    joints = joints or HUMANOID
    kids: dict[str | None, list[str]] = {}
    for name, (parent, _) in joints.items():
        kids.setdefault(parent, []).append(name)

    def joint(name: str, depth: int) -> list[str]:
        head = f"ROOT {name}" if depth == 0 else f"JOINT {name}"
        channels = _ROOT_CHANNELS if depth == 0 else "CHANNELS 3 Zrotation Xrotation Yrotation"
        lines = [head, "{", "OFFSET " + " ".join(map(str, joints[name][1])), channels]
        for child in kids.get(name, []):
            lines += joint(child, depth + 1)
        if name not in kids:
            lines += ["End Site", "{", "OFFSET 0 -5 0" if "Foot" in name else "OFFSET 0 10 0", "}"]
        return [*lines, "}"]

    row = " ".join(["0.5"] * (6 + 3 * (len(joints) - 1)))
    root = next(name for name, (parent, _) in joints.items() if parent is None)
    lines = ["HIERARCHY", *joint(root, 0), "MOTION", f"Frames: {frames}", "Frame Time: 0.033"]
    return "\n".join([*lines, *([row] * frames)]) + "\n"
