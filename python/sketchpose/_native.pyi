"""The compiled core (`crates/sketchpose-py`). Use the `sketchpose` package instead.

Its errors are the classes of `sketchpose.errors`, raised as `Class(field, problem)`."""

from collections.abc import Mapping, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Skeleton",
    "__version__",
    "project_limits",
    "solve",
    "solve_chain",
]

__version__: str

@final
class Skeleton:
    """A validated joint hierarchy (parents first) with segments and limits."""

    def __new__(cls, joints: Sequence[Mapping[str, Any]]) -> Skeleton: ...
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

def solve(
    skeleton: Skeleton,
    *,
    image_size: tuple[float, float],
    orient: Sequence[tuple[int, float, float]],
    targets: Sequence[tuple[int, float, float, Sequence[tuple[int, float, float]]]] = ...,
    camera: str = "weak-perspective",
    focal_px: float | None = None,
    principal_px: tuple[float, float] | None = None,
    solutions: int = 4,
    method: str = "posechain",
    max_iterations: int = 100,
    tolerance: float = 0.001,
    view: int = 0,
) -> dict[str, Any]: ...
def solve_chain(
    skeleton: Skeleton,
    *,
    method: str,
    chain: Sequence[int],
    effector: int,
    local_rotations: npt.NDArray[np.float64],
    root_rotation: npt.NDArray[np.float64],
    root_translation: npt.NDArray[np.float64],
    camera: str,
    intrinsic: float,
    principal_px: tuple[float, float],
    pixel: tuple[float, float],
    max_iterations: int = 100,
    tolerance: float = 0.001,
    repeats: int = 1,
    trace: bool = False,
) -> dict[str, Any]: ...
def project_limits(
    skeleton: Skeleton, local_rotations: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
