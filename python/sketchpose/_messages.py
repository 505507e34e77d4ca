r"""Pydantic's validation errors as one-line :class:`~sketchpose.errors.RequestError`\s.

A validator raises :func:`fail` with the problem in words, the place below the
validated value and the error class; :func:`from_validation_error` turns the first of
pydantic's errors into ``Class(field, problem)``, phrasing pydantic's own error types
(missing, wrong type, out of range, unknown field) the same way.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any, get_args

from pydantic import BaseModel, ValidationError
from pydantic_core import PydanticCustomError

from .errors import InvalidNumberError, RequestError


def fail(problem: str, subfield: str = "", kind: type[RequestError] = RequestError) -> PydanticCustomError:
    """An error raised inside a validator; ``subfield`` is relative to the validated value
    (``"[3].joint"``, ``"focal_px"``) and is appended to pydantic's location; ``kind`` is
    the :class:`RequestError` subclass the request's reader raises for it."""
    return PydanticCustomError(
        "sketchpose", "{reason}", {"reason": problem, "subfield": subfield, "kind": kind}
    )


def join_field(base: str, sub: str) -> str:
    if not sub:
        return base
    if not base:
        return sub.lstrip(".")
    return base + sub if sub.startswith("[") else f"{base}.{sub}"


def loc_to_field(loc: Sequence[int | str]) -> str:
    field = ""
    for part in loc:
        field = join_field(field, f"[{part}]" if isinstance(part, int) else str(part))
    return field


def show(value: Any, limit: int = 60) -> str:
    """A short, JSON-flavoured rendering of a bad input for an error message."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        text = repr(value)
    elif isinstance(value, float):
        if math.isnan(value):
            text = "NaN"
        elif math.isinf(value):
            text = "Infinity" if value > 0 else "-Infinity"
        else:
            text = repr(value)
    elif isinstance(value, int):
        text = str(value) if value.bit_length() < 200 else "a huge integer"
    else:
        try:
            text = json.dumps(value, allow_nan=True, default=repr)
        except (TypeError, ValueError, RecursionError):
            text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def kind_of(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Mapping):
        return "an object"
    if isinstance(value, (list, tuple)):
        return "a list"
    return f"a {type(value).__name__}"


def or_list(options: Sequence[str]) -> str:
    quoted = [repr(o) for o in options]
    if len(quoted) == 1:
        return quoted[0]
    return ", ".join(quoted[:-1]) + " or " + quoted[-1]


_XY_FIELDS = ("xy", "principal_px")


def _problem(root: type[BaseModel], err: Mapping[str, Any]) -> tuple[str, str]:
    """(field, human problem) for one pydantic error; the class is the one ``fail`` named."""
    loc = tuple(err.get("loc", ()))
    ctx = err.get("ctx") or {}
    typ = err.get("type", "")
    value = err.get("input")
    field = loc_to_field(loc)
    if typ == "sketchpose":
        return join_field(field, ctx.get("subfield", "")), str(ctx.get("reason", err.get("msg", "")))

    pair = next((str(p) for p in reversed(loc) if isinstance(p, str)), "")
    in_pair = pair in _XY_FIELDS
    if typ == "missing":
        if in_pair and loc and isinstance(loc[-1], int):  # [x] instead of [x, y]
            pair_field = loc_to_field(loc[:-1])
            return pair_field, f"must be [x, y] (2 numbers), got {show(value)}"
        return field, "is required"
    if typ == "extra_forbidden":
        allowed = _allowed_fields(root, loc[:-1])
        hint = f" (expected {', '.join(allowed)})" if allowed else ""
        return field, f"unknown field{hint}"
    if typ in ("too_long", "too_short") and in_pair and pair == str(loc[-1] if loc else ""):
        return field, f"must be [x, y] (2 numbers), got {show(value)}"
    if typ == "tuple_type" and in_pair:
        return field, f"must be [x, y] (2 numbers), got {kind_of(value)}"
    if typ == "finite_number":
        return field, f"must be a finite number, got {show(value)}"
    if typ in ("float_type", "float_parsing"):
        if isinstance(value, int) and not isinstance(value, bool):
            return field, "must be a finite number, got a number too large for a float"
        return field, f"must be a number, got {kind_of(value)} {show(value)}"
    if typ in ("int_type", "int_parsing", "int_from_float"):
        return field, f"must be an integer, got {kind_of(value)} {show(value)}"
    if typ in ("string_type", "string_unicode"):
        return field, f"must be a string, got {kind_of(value)} {show(value)}"
    if typ in ("model_type", "model_attributes_type", "dict_type"):
        return field, f"must be an object, got {kind_of(value)} {show(value)}"
    if typ in ("list_type", "tuple_type", "iterable_type"):
        return field, f"must be a list, got {kind_of(value)} {show(value)}"
    if typ == "greater_than":
        return field, f"must be > {ctx.get('gt')}"
    if typ == "greater_than_equal":
        return field, f"must be >= {ctx.get('ge')}"
    if typ == "less_than":
        return field, f"must be < {ctx.get('lt')}"
    if typ == "less_than_equal":
        return field, f"must be <= {ctx.get('le')}"
    if typ == "string_too_short":
        return field, "must not be empty"
    if typ == "literal_error":
        return (
            field,
            f"must be {ctx.get('expected', 'one of the allowed values')}, got {show(value)}",
        )
    message = str(err.get("msg", "is invalid"))
    message = message.removeprefix("Value error, ")
    return field, message[:1].lower() + message[1:]


def from_validation_error(root: type[BaseModel], exc: ValidationError) -> RequestError:
    """The first of pydantic's errors in validating ``root`` as a :class:`RequestError`
    (or the subclass its validator named)."""
    errors = exc.errors(include_url=False)
    if not errors:  # pragma: no cover - pydantic always reports at least one
        return RequestError("request", "is invalid")
    field, problem = _problem(root, errors[0])
    kind = (errors[0].get("ctx") or {}).get("kind", RequestError)
    if errors[0].get("type") == "finite_number":
        kind = InvalidNumberError
    return kind(field or "request", problem)


def _allowed_fields(root: type[BaseModel], loc: Sequence[int | str]) -> list[str]:
    """The field names of the model found at ``loc`` below ``root`` (for 'unknown field' hints)."""
    model: Any = root
    for part in loc:
        if isinstance(part, int):
            continue
        info = getattr(model, "model_fields", {}).get(part)
        if info is None:
            return []
        model = info.annotation
        for _ in range(3):  # unwrap list[...] / X | None
            args = [a for a in get_args(model) if isinstance(a, type) and issubclass(a, BaseModel)]
            if isinstance(model, type) and issubclass(model, BaseModel):
                break
            if not args:
                return []
            model = args[0]
    if isinstance(model, type) and issubclass(model, BaseModel):
        return list(model.model_fields)
    return []
