"""The OpenAPI description's extras: ``/api/pose`` reads its body itself (so that its
errors follow request v1) and answers with bytes, so its request and response schemas,
the wire's pydantic models (``sketchpose.wire``), are added by hand."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI

from ..wire import wire_schema

__all__ = ["POSE_OPENAPI", "add_pose_schemas"]

_REF = "#/components/schemas/"


def _json_body(model: str) -> dict[str, Any]:
    return {"content": {"application/json": {"schema": {"$ref": _REF + model}}}}


POSE_OPENAPI = {
    "requestBody": {"required": True, **_json_body("PoseRequest")},
    "responses": {"200": {"description": "The response v1", **_json_body("PoseResponse")}},
}
"""``/api/pose``'s request body and answer in the description."""


def add_pose_schemas(app: FastAPI) -> None:
    """Adds the request's and the response's models to ``app``'s OpenAPI components."""
    defs = wire_schema(_REF)["$defs"]
    plain_openapi = app.openapi

    def openapi() -> dict[str, Any]:
        described = plain_openapi()  # cached by FastAPI; adding the models is idempotent
        described["components"].setdefault("schemas", {}).update(defs)
        return described

    app.openapi = openapi  # type: ignore[method-assign]
