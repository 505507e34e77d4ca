"""The compiled core (`crates/sketchpose-py`). Use the `sketchpose` package instead.

Its errors are the classes of `sketchpose.errors`, raised as `Class(field, problem)`."""

from collections.abc import Mapping, Sequence
from typing import Any, Literal, TypedDict, final

import numpy as np
import numpy.typing as npt
from typing_extensions import NotRequired

__all__ = [
    "MARK_MARGIN",
    "MAX_IMAGE_SIDE_PX",
    "PRIOR_J_PER_NAT",
    "Skeleton",
    "__version__",
    "forward_kinematics",
    "limit_admits",
    "plausibility",
    "project_limits",
    "rotation_between",
    "solve",
    "solve_chain",
    "solve_frames",
]

__version__: str
PRIOR_J_PER_NAT: float
"""What one nat of a limb's surprise under the learned pose prior costs, joules."""
MARK_MARGIN: float
"""How far outside the image a mark may lie, as a share of its width and height."""
MAX_IMAGE_SIDE_PX: float
"""The widest and tallest image a request may have, pixels."""

@final
class Skeleton:
    """A validated joint hierarchy (parents first) with segments and limits."""

    def __new__(
        cls, joints: Sequence[Mapping[str, Any]], priors: Sequence[Mapping[str, Any]] = ...
    ) -> Skeleton: ...
    def __len__(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def parents(self) -> list[int | None]: ...
    @property
    def mass_kg(self) -> float: ...
    def find(self, name: str) -> int | None: ...
    def chain(self, effector: int) -> list[int]: ...
    def bones(self) -> npt.NDArray[np.float64]: ...
    def forward(
        self,
        local_rotations: npt.NDArray[np.float64],
        root_rotation: npt.NDArray[np.float64] | None = None,
        root_translation: npt.NDArray[np.float64] | None = None,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def forward_positions(
        self,
        local_rotations: npt.NDArray[np.float64],
        root_rotations: npt.NDArray[np.float64],
        root_translations: npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]: ...

_FloatArray = npt.NDArray[np.float64]

class _Orientation(TypedDict):
    """An orientation hypothesis; ``scale_px_per_m`` for a weak-perspective camera,
    ``focal_px`` for a perspective one."""

    camera_model: Literal["weak-perspective", "perspective"]
    scale_px_per_m: NotRequired[float]
    focal_px: NotRequired[float]
    principal_px: list[float]
    P: _FloatArray
    rotation: _FloatArray
    translation: _FloatArray
    residuals_px: list[float]
    residual_px: float
    iterations: int
    converged: bool

class _LimbSolution(TypedDict):
    work_j: float
    net_potential_j: float
    error_px: float
    error_m: float
    converged: bool
    iterations: int
    time_us: float
    local_rotations: _FloatArray

class _LimbResult(TypedDict):
    target: int
    chain: list[int]
    solutions: list[_LimbSolution]

class _Plausibility(TypedDict):
    balance_j: float
    intersection_j: float
    comfort_j: float
    prior_j: float

class _BodySolution(TypedDict):
    limbs: list[int]
    work_j: float
    net_potential_j: float
    plausibility: _Plausibility
    error_px: float
    face_px: float | None
    converged: bool
    iterations: int
    time_us: float
    local_rotations: _FloatArray
    world_rotations: _FloatArray
    positions: _FloatArray

class _TorsoStart(TypedDict):
    mode: str
    residual_px: float
    note: str | None

class _SolveResult(TypedDict):
    """What ``solve`` returns: the keys are the package's vocabulary."""

    orientation: _Orientation
    alternatives: list[_Orientation]
    choice: str
    bone_scales: _FloatArray
    limbs: list[_LimbResult]
    solutions: list[_BodySolution]
    torso: _TorsoStart

class _ChainProblem(TypedDict):
    """One chain for ``solve_chain``: rotating joints root first, each the parent of the
    next, then ``effector``; the full-body start pose; the camera; the effector's pixel."""

    chain: Sequence[int]
    effector: int
    local_rotations: _FloatArray
    root_rotation: _FloatArray
    root_translation: _FloatArray
    camera: str
    intrinsic: float
    principal_px: tuple[float, float]
    pixel: tuple[float, float]
    max_iterations: int
    tolerance: float

def solve(
    skeleton: Skeleton,
    *,
    image_size: tuple[float, float],
    orient: Sequence[tuple[int, float, float]],
    targets: Sequence[
        tuple[int, float, float, Sequence[tuple[int, float, float]], tuple[float, float] | None]
    ] = ...,
    face: Sequence[tuple[int, float, float]] = ...,
    camera: str = "weak-perspective",
    focal_px: float | None = None,
    principal_px: tuple[float, float] | None = None,
    solutions: int = 4,
    method: str = "posechain",
    rank_by: str = "plausibility",
    torso: str = "flexible",
    max_iterations: int = 100,
    tolerance: float = 0.001,
    view: int = 0,
    proportions: str = "actor",
) -> _SolveResult: ...
def solve_frames(
    skeleton: Skeleton, requests: Sequence[Mapping[str, Any]], *, views: int = 1, workers: int = 1
) -> list[list[_SolveResult]]:
    """``solve`` of each request (its keywords, ``view`` left out) in the views ``0`` to
    ``views - 1`` (fewer where its marks give fewer), the orientation found once, on
    ``workers`` threads; the first failing request's error is raised."""

def solve_chain(
    skeleton: Skeleton, problem: _ChainProblem, *, method: str, repeats: int = 1, trace: bool = False
) -> dict[str, Any]: ...
def project_limits(
    skeleton: Skeleton, local_rotations: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def plausibility(
    skeleton: Skeleton,
    start_rotations: npt.NDArray[np.float64],
    local_rotations: npt.NDArray[np.float64],
    root_rotation: _FloatArray,
    root_translation: _FloatArray,
    targets: Sequence[int],
) -> tuple[float, float, float, float]:
    """``(balance_j, intersection_j, comfort_j, prior_j)`` of ``local_rotations`` whose limbs (those
    of the joints ``targets``) were posed from ``start_rotations``, as ``solve`` scores its
    solutions; both poses placed by ``root_rotation`` and ``root_translation``."""

def limit_admits(limit: Mapping[str, Any], delta: _FloatArray, bone: _FloatArray) -> bool:
    """Whether a joint limit (the actor's limit dict) admits the rotation ``delta``
    ``[x, y, z, w]`` from the rest rotation, the rest bone direction being ``bone``."""

def rotation_between(a: _FloatArray, b: _FloatArray) -> _FloatArray:
    """The minimal rotation ``[x, y, z, w]`` turning direction ``a`` onto ``b``."""

def forward_kinematics(
    parents: Sequence[int | None], offsets: _FloatArray, rotations: _FloatArray
) -> tuple[_FloatArray, _FloatArray]:
    """Positions ``(n, 3)`` and world rotations ``(n, 4)`` of a joint tree, parents first:
    each joint's offset in its parent's frame and local rotation (a root's in the world)."""
