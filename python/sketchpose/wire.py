"""The wire's JSON schema: the request's and the response's pydantic models in one
``$defs``, as the web app's generated types (``web/src/wire.gen.ts``, ``make types``) and
the server's OpenAPI description read them.

The response is taken in serialization mode (what the server sends), the request in
validation mode (what the page may send). The models are merged under their class
names and rewritten where a generator would read them badly:
- a name both define (each has a ``Camera``) gets its side's prefix: ``RequestCamera``,
  ``ResponseCamera``;
- only models keep a ``title`` (json-schema-to-typescript makes a named type of each);
- an optional ``X | None`` field becomes an optional ``X``: requests and responses are
  written without their None fields, so null never crosses the wire;
- a tuple's ``prefixItems`` becomes the draft-07 ``items`` list the generator reads.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from .request import PoseRequest
from .response import PoseResponse

__all__ = ["wire_schema"]

SIDES: list[tuple[type[BaseModel], str, str]] = [
    (PoseRequest, "validation", "Request"),
    (PoseResponse, "serialization", "Response"),
]
_REF = "#/$defs/"


def side_defs(model: type[BaseModel], mode: str) -> dict[str, Any]:
    """Every model one side uses, by class name, the top-level one included."""
    schema = model.model_json_schema(mode=mode, ref_template=_REF + "{model}")  # type: ignore[arg-type]
    defs = schema.pop("$defs", {})
    defs[model.__name__] = schema
    return defs


def map_refs(node: Any, ref_to: Callable[[str], str]) -> Any:
    """``node`` with each reference to a model ``"#/$defs/<name>"`` replaced by
    ``ref_to(name)``."""
    if isinstance(node, dict):
        out = {k: map_refs(v, ref_to) for k, v in node.items()}
        ref = out.get("$ref")
        if isinstance(ref, str) and ref.startswith(_REF):
            out["$ref"] = ref_to(ref[len(_REF) :])
        return out
    if isinstance(node, list):
        return [map_refs(v, ref_to) for v in node]
    return node


def without_null(schema: dict[str, Any]) -> dict[str, Any]:
    branches = [b for b in schema.get("anyOf", []) if b != {"type": "null"}]
    if len(branches) == len(schema.get("anyOf", [])):
        return schema
    rest = {k: v for k, v in schema.items() if k != "anyOf" and not (k == "default" and v is None)}
    return {**branches[0], **rest} if len(branches) == 1 else {**rest, "anyOf": branches}


def rewrite(node: Any) -> Any:
    """Below a model's top level: no titles, tuples as `items` lists, optional fields
    without their null branch."""
    if isinstance(node, list):
        return [rewrite(v) for v in node]
    if not isinstance(node, dict):
        return node
    # A title is a string; a property named "title" would be a schema.
    out = {k: rewrite(v) for k, v in node.items() if not (k == "title" and isinstance(v, str))}
    if "prefixItems" in out:
        out["items"] = out.pop("prefixItems")
    if isinstance(out.get("properties"), dict):
        required = set(out.get("required", []))
        out["properties"] = {
            name: prop if name in required else without_null(prop) for name, prop in out["properties"].items()
        }
    return out


def wire_schema(ref: str = _REF) -> dict[str, Any]:
    """The combined schema; its references point at ``ref`` + name (``"#/$defs/"``, or
    ``"#/components/schemas/"`` for an OpenAPI description)."""
    sides = [(side_defs(model, mode), prefix) for model, mode, prefix in SIDES]
    clash = set(sides[0][0]) & set(sides[1][0])
    defs: dict[str, Any] = {}
    for side, prefix in sides:
        names = {n: prefix + n for n in clash}
        for name, schema in map_refs(side, lambda n, names=names: _REF + names.get(n, n)).items():
            defs[names.get(name, name)] = schema
    models = {name: {"title": name, **rewrite(schema)} for name, schema in sorted(defs.items())}
    if ref != _REF:
        models = map_refs(models, lambda n: ref + n)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Wire",
        "description": "Every message on the wire: a request (v1) or its response (v1).",
        "anyOf": [{"$ref": ref + model.__name__} for model, _, _ in SIDES],
        "$defs": models,
    }
