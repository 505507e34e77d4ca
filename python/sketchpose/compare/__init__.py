"""Two postures compared joint by joint (``sketchpose compare A B``): the therapist's and
the coach's use, a pose against a reference.

``read.py`` reads each side (a ``pose.json``, a page's exported pose, a saved session,
posed again, or a BVH clip's frame) as a :class:`ComparedPose`; ``difference.py`` gives
each joint's angle between the two local rotations and the angle between its bone's
world directions, largest first; ``write.py`` writes ``compare.csv`` and ``compare.png``
(both poses in front, side and top views) as one set.
"""

from __future__ import annotations

from .difference import JointDifference, differences, rotation_angle_deg
from .pose import ComparedPose
from .read import read_pose
from .write import COMPARE_NAMES, write_comparison

__all__ = [
    "COMPARE_NAMES",
    "ComparedPose",
    "JointDifference",
    "differences",
    "read_pose",
    "rotation_angle_deg",
    "write_comparison",
]
