"""Face sites: the nose, eyes and ears as points on a humanoid's head.

Their rest positions are relative to the mid-shoulder point, in torso lengths (mid-hip to
mid-shoulder height; x to the actor's left, y up, z forward), from MediaPipe's world
landmarks on the two shared photos, made left-right symmetric (``docs/conventions.md``).
An actor gets them as massless, fixed joints (``Actor.with_face_sites``): under its head,
so that face marks turn the head, or under its neck, rigid with the torso, when they stand
in for torso marks on an upper-body photo.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["FACE_SITES", "mirrored_site"]

FACE_SITES: Mapping[str, tuple[float, float, float]] = {
    "Nose": (0.0, 0.37, 0.34),
    "LeftEye": (0.035, 0.445, 0.30),
    "RightEye": (-0.035, 0.445, 0.30),
    "LeftEar": (0.16, 0.39, 0.10),
    "RightEar": (-0.16, 0.39, 0.10),
}
"""Each face site's rest position from the mid-shoulder point, in torso lengths."""


def mirrored_site(name: str) -> str:
    """The site on the other side (``LeftEye`` -> ``RightEye``; the nose is its own)."""
    for a, b in (("Left", "Right"), ("Right", "Left")):
        if name.startswith(a):
            return b + name[len(a) :]
    return name
