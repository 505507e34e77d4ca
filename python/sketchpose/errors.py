"""One family of errors for bad input: every one is an :class:`InputError`.

``InputError(field, problem)`` names the offending value (``"orient[2].xy"``,
``"camera.model"``, ``"actor"``) and says what is wrong with it; ``str(err)`` is the one
line ``"<field>: <problem>"``. The core's errors arrive through ``sketchpose._native``
as the subclasses below, so ``except sketchpose.InputError`` catches every bad request,
rig or actor, and nothing else: any other exception is a defect of sketchpose.

>>> err = MarkOutsideImageError("orient[0].xy", "(900.0, 10.0) is outside the 216x475 image")
>>> isinstance(err, RequestError), isinstance(err, InputError), isinstance(err, ValueError)
(True, True, True)
>>> str(err)
'orient[0].xy: (900.0, 10.0) is outside the 216x475 image'
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "BadTargetError",
    "DegenerateMarksError",
    "DuplicateJointError",
    "InputError",
    "InvalidNumberError",
    "InvalidSkeletonError",
    "MarkOutsideImageError",
    "NotRigidError",
    "RequestError",
    "RigError",
    "TooFewMarksError",
    "UnknownJointError",
    "did_you_mean",
]


class InputError(ValueError):
    """Input that sketchpose cannot use; ``field`` names it and ``problem`` says why."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = " ".join(str(problem).split())  # always one line
        super().__init__(f"{self.field}: {self.problem}")

    def __reduce__(self) -> tuple[type[InputError], tuple[str, str]]:
        # Pickles (Dask, multiprocessing) rebuild it from its data, not from str(self).
        return (type(self), (self.field, self.problem))


class RequestError(InputError):
    """A request that does not follow the contract of ``docs/request-v1.md``."""


class TooFewMarksError(RequestError):
    """Fewer marks than the step needs (five on the torso to orient)."""


class InvalidNumberError(RequestError):
    """A number that is not finite, or not positive where it must be."""


class MarkOutsideImageError(RequestError):
    """A mark outside the image."""


class UnknownJointError(RequestError):
    """A joint the actor does not have."""


class DuplicateJointError(RequestError):
    """A joint marked twice."""


class NotRigidError(RequestError):
    """An orientation mark on a joint that does not move with the torso."""


class DegenerateMarksError(RequestError):
    """Orientation marks that coincide or lie on one line."""


class BadTargetError(RequestError):
    """A target or via mark that cannot be posed (no limb above it, not on its limb)."""


class InvalidSkeletonError(InputError):
    """An actor definition that is not a valid skeleton."""


class RigError(InputError):
    """A rig file that cannot be read or written; ``problem`` names the file, the place
    in it and what is wrong or unsupported."""

    def __init__(self, problem: str, field: str = "actor") -> None:
        super().__init__(field, problem)


def did_you_mean(name: str, known: Iterable[str], what: str = "joint") -> str:
    """``"unknown joint 'Hip'; did you mean 'Hips'?"``, or the known names when none is close.

    >>> did_you_mean("Hip", ["Hips", "Spine", "Neck"])
    "unknown joint 'Hip'; did you mean 'Hips'?"
    >>> did_you_mean("Tail", ["Hips", "Spine"])
    "unknown joint 'Tail'; expected one of 'Hips', 'Spine'"
    """
    names = list(known)
    close = difflib.get_close_matches(name, names, n=1)
    if close:
        return f"unknown {what} {name!r}; did you mean {close[0]!r}?"
    shown = ", ".join(repr(n) for n in names[:40])
    more = f" and {len(names) - 40} more" if len(names) > 40 else ""
    return f"unknown {what} {name!r}; expected one of {shown}{more}"
