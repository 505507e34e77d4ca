"""The error every rig reader and writer raises for a file it cannot use."""

from __future__ import annotations

from .._native import InputError


class RigError(InputError):
    """A rig file that cannot be read or written (a ``ValueError``); the message names the
    file, the place in it and the problem or unsupported feature, on one line."""

    def __init__(self, message: str, field: str = "actor") -> None:
        super().__init__(message)
        self.field = field
