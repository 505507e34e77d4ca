"""sketchpose: pose a 3D character from a 2D picture.

>>> import sketchpose as sp
>>> actor = sp.Actor.default()
>>> result = sp.pose(actor, sp.demo_request())
>>> result.solutions[0].work_j >= 0
True
"""

from ._native import __version__
from .actor import Actor
from .api import orient, pose
from .demo import demo_request
from .errors import (
    BadTargetError,
    DegenerateMarksError,
    DuplicateJointError,
    InputError,
    InvalidNumberError,
    InvalidSkeletonError,
    MarkOutsideImageError,
    NotRigidError,
    RequestError,
    RigError,
    TooFewMarksError,
    UnknownJointError,
)
from .request import METHODS, PoseRequest, parse_request
from .result import Limb, LimbSolution, Orientation, PoseResult, Solution

__all__ = [
    "METHODS",
    "Actor",
    "BadTargetError",
    "DegenerateMarksError",
    "DuplicateJointError",
    "InputError",
    "InvalidNumberError",
    "InvalidSkeletonError",
    "Limb",
    "LimbSolution",
    "MarkOutsideImageError",
    "NotRigidError",
    "Orientation",
    "PoseRequest",
    "PoseResult",
    "RequestError",
    "RigError",
    "Solution",
    "TooFewMarksError",
    "UnknownJointError",
    "__version__",
    "demo_request",
    "orient",
    "parse_request",
    "pose",
]
