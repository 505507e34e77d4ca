"""The OpenAPI description's extras: ``/api/pose`` reads its body itself (so that its
errors follow request v1) and answers with bytes, so its request and response schemas,
the wire's pydantic models (``sketchpose.wire``), are added by hand."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fastapi import FastAPI

from ..errors import InputError
from ..wire import wire_schema

__all__ = ["POSE_OPENAPI", "add_pose_schemas", "pose_query"]

_REF = "#/components/schemas/"


def _json_body(model: str) -> dict[str, Any]:
    return {"content": {"application/json": {"schema": {"$ref": _REF + model}}}}


POSE_OPENAPI = {
    "parameters": [
        {
            "name": "view",
            "in": "query",
            "schema": {"type": "integer", "minimum": 0, "default": 0},
            "description": "0: the chosen orientation; 1: its (depth-mirrored) alternative",
        },
        {
            "name": "limb_poses",
            "in": "query",
            "schema": {"type": "boolean", "default": False},
            "description": "also return each limb solution's chain rotations (outside v1)",
        },
    ],
    "requestBody": {"required": True, **_json_body("PoseRequest")},
    "responses": {"200": {"description": "The response v1", **_json_body("PoseResponse")}},
}
"""``/api/pose``'s query, request body and answer in the description."""

_TRUE, _FALSE = ("true", "1", "yes", "on"), ("false", "0", "no", "off")


def pose_query(query: Mapping[str, str]) -> tuple[bool, int]:
    """``(limb_poses, view)`` from ``/api/pose``'s query; an ``InputError`` naming the
    parameter for a bad value (FastAPI's spelling of booleans is accepted)."""
    unknown = sorted(set(query) - {"view", "limb_poses"})
    if unknown:
        raise InputError(unknown[0], "unknown query parameter; expected view or limb_poses")
    flag = query.get("limb_poses", "false").lower()
    if flag not in _TRUE + _FALSE:
        raise InputError("limb_poses", f"must be true or false, got {flag[:20]!r}")
    view = query.get("view", "0")
    if not (view.isascii() and view.isdigit() and len(view) < 10):
        raise InputError("view", f"must be an integer >= 0, got {view[:20]!r}")
    return flag in _TRUE, int(view)


def add_pose_schemas(app: FastAPI) -> None:
    """Adds the request's and the response's models to ``app``'s OpenAPI components."""
    defs = wire_schema(_REF)["$defs"]
    plain_openapi = app.openapi

    def openapi() -> dict[str, Any]:
        described = plain_openapi()  # cached by FastAPI; adding the models is idempotent
        described["components"].setdefault("schemas", {}).update(defs)
        # FastAPI merges openapi_extra into its own guess of the answer (a string); the
        # answer is exactly the response model.
        described["paths"]["/api/pose"]["post"]["responses"]["200"] = POSE_OPENAPI["responses"]["200"]
        return described

    app.openapi = openapi  # type: ignore[method-assign]
