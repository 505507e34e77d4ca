"""Writes the wire's JSON schema, web/src/wire.schema.json, from the pydantic models.

The web app's types (web/src/wire.gen.ts) are generated from this file by
json-schema-to-typescript (web/scripts/wire-types.mjs); `make types` runs both and
`make lint` fails when either committed file is stale.

The response is taken in serialization mode (what the server sends), the request in
validation mode (what the page may send). The two schemas are merged into one `$defs`,
each model under its class name, and rewritten where the generator would read them
badly:
- a name both define (each has a `Camera`) gets its side's prefix: `RequestCamera`,
  `ResponseCamera`;
- only models keep a `title` (the generator makes a named type of every title);
- an optional `X | None` field becomes an optional `X`: requests and responses are
  written without their None fields (`model_dump(exclude_none=True)`), so null never
  crosses the wire;
- a tuple's `prefixItems` becomes the draft-07 `items` list the generator reads.

Usage: python scripts/wire_schema.py [OUT]   (default web/src/wire.schema.json)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from sketchpose.request import PoseRequest
from sketchpose.response import PoseResponse

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "web" / "src" / "wire.schema.json"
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


def rename_refs(node: Any, names: dict[str, str]) -> Any:
    if isinstance(node, dict):
        out = {k: rename_refs(v, names) for k, v in node.items()}
        ref = out.get("$ref", "")
        if ref.startswith(_REF) and ref[len(_REF) :] in names:
            out["$ref"] = _REF + names[ref[len(_REF) :]]
        return out
    if isinstance(node, list):
        return [rename_refs(v, names) for v in node]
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


def wire_schema() -> dict[str, Any]:
    sides = [(side_defs(model, mode), prefix) for model, mode, prefix in SIDES]
    clash = set(sides[0][0]) & set(sides[1][0])
    defs: dict[str, Any] = {}
    for side, prefix in sides:
        names = {n: prefix + n for n in clash}
        for name, schema in rename_refs(side, names).items():
            defs[names.get(name, name)] = schema
    models = {name: {"title": name, **rewrite(schema)} for name, schema in sorted(defs.items())}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Wire",
        "description": "Every message on the wire: a request (v1) or its response (v1).",
        "anyOf": [{"$ref": _REF + model.__name__} for model, _, _ in SIDES],
        "$defs": models,
    }


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT
    out.write_text(json.dumps(wire_schema(), indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
