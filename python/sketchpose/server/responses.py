"""JSON bodies as bytes, written by orjson (about ten times faster than ``json.dumps`` on
a pose's floats), and the one place a pose answer is made."""

from __future__ import annotations

from typing import Any

import orjson
from starlette.responses import Response

from ..result import PoseResult

__all__ = ["JSONBytes", "pose_body"]


class JSONBytes(Response):
    """A JSON response serialised by orjson (NumPy arrays included)."""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return orjson.dumps(content, option=orjson.OPT_SERIALIZE_NUMPY)


def pose_body(result: PoseResult, limb_poses: bool) -> bytes:
    """The v1 response of ``POST /api/pose``; with ``limb_poses`` also each limb solution's
    chain rotations (outside v1), so a client can combine limb choices that no full-body
    solution holds: ``limb_poses[limb][rank - 1][joint]``."""
    return orjson.dumps(result.to_json(limb_poses=limb_poses))
