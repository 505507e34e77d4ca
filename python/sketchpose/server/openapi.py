"""The OpenAPI description's extras: ``/api/pose`` reads its body itself (so that its
errors follow request v1), so the request's JSON schema is added by hand."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI

from ..request import PoseRequest

__all__ = ["POSE_REQUEST_BODY", "add_request_schema"]

POSE_REQUEST_BODY = {
    "required": True,
    "content": {"application/json": {"schema": {"$ref": "#/components/schemas/PoseRequest"}}},
}
"""``/api/pose``'s ``requestBody`` in the description."""


def add_request_schema(app: FastAPI) -> None:
    """Adds ``PoseRequest`` and the models it uses to ``app``'s OpenAPI components."""
    schema = PoseRequest.model_json_schema(ref_template="#/components/schemas/{model}")
    defs = {**schema.pop("$defs", {}), "PoseRequest": schema}
    plain_openapi = app.openapi

    def openapi() -> dict[str, Any]:
        described = plain_openapi()  # cached by FastAPI; adding the models is idempotent
        described["components"].setdefault("schemas", {}).update(defs)
        return described

    app.openapi = openapi  # type: ignore[method-assign]
