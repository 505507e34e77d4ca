"""The request/response JSON contract, version 1.

A *request* says which picture to match and where the user clicked: the image size, the
camera model, at least five orientation marks on the rigid torso, and optional limb
targets (each with optional intermediate "via" marks such as an elbow or a knee).
The command-line tool and the local server share this one schema; see
``docs/request-v1.md`` for the contract in prose.

Conventions: image pixels with the origin at the top-left corner, x to the right and y
down; metres; world +Y up; quaternions ``[x, y, z, w]``.

Use :func:`parse_request` to read a request (JSON text or an already decoded object).
Every problem is reported as one :class:`RequestError` (a :class:`ValueError`) whose
``field`` names the offending value in ``a[2].b`` style and whose ``str()`` is one line,
``"<field>: <problem>"``. :func:`validate_response` checks the shape of a response.
"""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Annotated, Any, Literal, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

__all__ = [
    "CAMERA_MODELS",
    "MAX_SOLUTIONS",
    "METHODS",
    "MIN_ORIENT_MARKS",
    "REQUEST_VERSION",
    "RESPONSE_VERSION",
    "Camera",
    "Image",
    "Mark",
    "PoseRequest",
    "RequestError",
    "Target",
    "check_joints",
    "parse_request",
    "validate_response",
]

REQUEST_VERSION = 1
"""The request version this module reads and writes."""

RESPONSE_VERSION = 1
"""The response version :func:`validate_response` checks."""

MIN_ORIENT_MARKS = 5
"""Fewest orientation marks a request may carry (the paper's five correspondences)."""

MAX_SOLUTIONS = 32
"""Most solutions a request may ask for."""

CameraModel = Literal["weak-perspective", "perspective"]
Method = Literal["posechain", "jacobian", "closest-point", "closest-point-jacobian", "ccd", "fabrik"]
CAMERA_MODELS: tuple[str, ...] = get_args(CameraModel)
METHODS: tuple[str, ...] = get_args(Method)


# --------------------------------------------------------------------------- errors


class RequestError(ValueError):
    """A request (or response) that does not follow the contract.

    ``field`` names the offending value (``"orient[2].xy"``, ``"camera.model"``, or
    ``"request"`` for the document as a whole) and ``problem`` says what is wrong;
    ``str(err)`` is the single line ``"<field>: <problem>"``.
    """

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = " ".join(str(problem).split())  # always one line
        super().__init__(f"{self.field}: {self.problem}")


def _fail(problem: str, subfield: str = "") -> PydanticCustomError:
    """An error raised inside a validator; ``subfield`` is relative to the validated value
    (``"[3].joint"``, ``"focal_px"``) and is appended to pydantic's location."""
    return PydanticCustomError("sketchpose", "{reason}", {"reason": problem, "subfield": subfield})


def _join(base: str, sub: str) -> str:
    if not sub:
        return base
    if not base:
        return sub.lstrip(".")
    return base + sub if sub.startswith("[") else f"{base}.{sub}"


def _loc_to_field(loc: Sequence[int | str]) -> str:
    field = ""
    for part in loc:
        field = _join(field, f"[{part}]" if isinstance(part, int) else str(part))
    return field


def _show(value: Any, limit: int = 60) -> str:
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


def _kind(value: Any) -> str:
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


def _or_list(options: Sequence[str]) -> str:
    quoted = [repr(o) for o in options]
    if len(quoted) == 1:
        return quoted[0]
    return ", ".join(quoted[:-1]) + " or " + quoted[-1]


_XY_FIELDS = ("xy", "principal_px")


def _problem(err: Mapping[str, Any]) -> tuple[str, str]:
    """(field, human problem) for one pydantic error."""
    loc = tuple(err.get("loc", ()))
    ctx = err.get("ctx") or {}
    typ = err.get("type", "")
    value = err.get("input")
    field = _loc_to_field(loc)
    if typ == "sketchpose":
        return _join(field, ctx.get("subfield", "")), str(ctx.get("reason", err.get("msg", "")))

    pair = next((str(p) for p in reversed(loc) if isinstance(p, str)), "")
    in_pair = pair in _XY_FIELDS
    if typ == "missing":
        if in_pair and loc and isinstance(loc[-1], int):  # [x] instead of [x, y]
            pair_field = _loc_to_field(loc[:-1])
            return pair_field, f"must be [x, y] (2 numbers), got {_show(value)}"
        return field, "is required"
    if typ == "extra_forbidden":
        allowed = _allowed_fields(loc[:-1])
        hint = f" (expected {', '.join(allowed)})" if allowed else ""
        return field, f"unknown field{hint}"
    if typ in ("too_long", "too_short") and in_pair and pair == str(loc[-1] if loc else ""):
        return field, f"must be [x, y] (2 numbers), got {_show(value)}"
    if typ == "tuple_type" and in_pair:
        return field, f"must be [x, y] (2 numbers), got {_kind(value)}"
    if typ == "finite_number":
        return field, f"must be a finite number, got {_show(value)}"
    if typ in ("float_type", "float_parsing"):
        if isinstance(value, int) and not isinstance(value, bool):
            return field, "must be a finite number, got a number too large for a float"
        return field, f"must be a number, got {_kind(value)} {_show(value)}"
    if typ in ("int_type", "int_parsing", "int_from_float"):
        return field, f"must be an integer, got {_kind(value)} {_show(value)}"
    if typ in ("string_type", "string_unicode"):
        return field, f"must be a string, got {_kind(value)} {_show(value)}"
    if typ in ("model_type", "model_attributes_type", "dict_type"):
        return field, f"must be an object, got {_kind(value)} {_show(value)}"
    if typ in ("list_type", "tuple_type", "iterable_type"):
        return field, f"must be a list, got {_kind(value)} {_show(value)}"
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
            f"must be {ctx.get('expected', 'one of the allowed values')}, got {_show(value)}",
        )
    message = str(err.get("msg", "is invalid"))
    message = message.removeprefix("Value error, ")
    return field, message[:1].lower() + message[1:]


def _from_validation_error(exc: ValidationError) -> RequestError:
    """The first of pydantic's errors as a :class:`RequestError`."""
    errors = exc.errors(include_url=False)
    if not errors:  # pragma: no cover - pydantic always reports at least one
        return RequestError("request", "is invalid")
    field, problem = _problem(errors[0])
    return RequestError(field or "request", problem)


# --------------------------------------------------------------------------- models

# A number: an int or a float, never a string or a boolean; finite (allow_inf_nan=False).
_Finite = Annotated[float, Strict()]
# An integer: never a float (not even 2.0), a string or a boolean.
_Int = Annotated[int, Strict()]
_Name = Annotated[str, Strict(), Field(min_length=1)]
XY = tuple[_Finite, _Finite]

_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class Image(BaseModel):
    """The picture the marks were made on.

    ``width`` and ``height`` (pixels, integers > 0) define the mark coordinate frame: the
    origin is the top-left corner, x grows to the right and y downwards, and a mark must
    lie in ``[0, width] x [0, height]``. ``path`` optionally names the picture file
    (relative paths are relative to the request file); it is only used for overlays.
    """

    model_config = _CONFIG

    width: Annotated[_Int, Field(gt=0)]
    height: Annotated[_Int, Field(gt=0)]
    path: _Name | None = None


class Camera(BaseModel):
    """How the picture was taken.

    ``"weak-perspective"`` (the default; for sketches): ``u = cx + s*X``,
    ``v = cy - s*Y`` with one unknown scale ``s``. ``"perspective"`` (photographs): a
    pinhole camera at the world origin looking along -Z with image-up = world +Y,
    ``u = cx + f*X/(-Z)``, ``v = cy - f*Y/(-Z)``, where ``focal_px`` (``f``, pixels) is
    required. ``principal_px`` (``[cx, cy]``, pixels) defaults to the image centre.
    """

    model_config = _CONFIG

    model: CameraModel = "weak-perspective"
    focal_px: _Finite | None = None
    principal_px: XY | None = None

    @field_validator("model", mode="before")
    @classmethod
    def _known_model(cls, value: Any) -> Any:
        if value not in CAMERA_MODELS or not isinstance(value, str):
            raise _fail(f"unknown camera model {_show(value)}; expected {_or_list(CAMERA_MODELS)}")
        return value

    @model_validator(mode="after")
    def _focal_matches_model(self) -> Camera:
        if self.model == "perspective":
            if self.focal_px is None:
                raise _fail(
                    "is required for the 'perspective' camera model (the focal length in pixels)",
                    "focal_px",
                )
            if self.focal_px <= 0:
                raise _fail(f"must be > 0, got {_show(self.focal_px)}", "focal_px")
        elif self.focal_px is not None:
            raise _fail(
                f"is only used by the 'perspective' camera model; remove it or set camera.model "
                f"to 'perspective' (camera.model is {self.model!r})",
                "focal_px",
            )
        return self


class Mark(BaseModel):
    """One click: the pixel ``xy`` (``[x, y]``, image pixels) where ``joint`` (a joint
    name of the actor, e.g. ``"LeftArm"``) appears in the picture."""

    model_config = _CONFIG

    joint: _Name
    xy: XY


class Target(Mark):
    """A limb target: the end effector ``joint`` should project onto ``xy``.

    ``via`` lists optional intermediate marks on the same limb (an elbow for a hand, a
    knee for a foot), ordered from the chain root outwards; the upper part of the chain
    is posed onto them first.
    """

    via: list[Mark] = []

    @field_validator("via")
    @classmethod
    def _distinct_via(cls, via: list[Mark]) -> list[Mark]:
        _check_distinct(via, "is marked twice in via", "via")
        return via

    @model_validator(mode="after")
    def _via_is_not_target(self) -> Target:
        for i, mark in enumerate(self.via):
            if mark.joint == self.joint:
                raise _fail(
                    f"{mark.joint!r} is the target itself; a via mark must be a joint above it",
                    f"via[{i}].joint",
                )
        return self


def _check_distinct(marks: Sequence[Mark], what: str, name: str) -> None:
    seen: dict[str, int] = {}
    for i, mark in enumerate(marks):
        if mark.joint in seen:
            also = f"{name}[{seen[mark.joint]}]"
            raise _fail(f"{mark.joint!r} {what} (also {also})", f"[{i}].joint")
        seen[mark.joint] = i


def _is_supported_version(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value == REQUEST_VERSION


def _version_problem(value: Any) -> str:
    return f"unsupported version {_show(value)}; this sketchpose reads version {REQUEST_VERSION}"


class PoseRequest(BaseModel):
    """A request to orient and pose an actor to match a picture (version 1).

    Fields: ``version`` (must be 1), ``actor`` (``"default"`` or the path of a ``.bvh``,
    ``.glb`` or ``.gltf`` rig; the CLI reads it relative to the request file), ``image``
    (:class:`Image`), ``camera`` (:class:`Camera`), ``orient``
    (at least five :class:`Mark` on rigid torso joints, distinct), ``targets``
    (:class:`Target` list, distinct joints), ``solutions`` (1..32, how many alternatives
    to return) and ``method`` (``"posechain"``, or a baseline of ``METHODS``, see
    ``docs/methods.md``). Every mark must lie inside the image.
    Instances are immutable; use ``model_copy(update=...)`` to derive a variant.
    """

    model_config = _CONFIG

    version: Literal[1]
    actor: _Name = "default"
    image: Image
    camera: Camera = Camera()
    orient: list[Mark]
    targets: list[Target] = []
    solutions: Annotated[_Int, Field(ge=1, le=MAX_SOLUTIONS)] = 4
    method: Method = "posechain"

    @field_validator("version", mode="before")
    @classmethod
    def _supported_version(cls, value: Any) -> Any:
        if not _is_supported_version(value):
            raise _fail(_version_problem(value))
        return value

    @field_validator("orient")
    @classmethod
    def _enough_distinct_marks(cls, orient: list[Mark]) -> list[Mark]:
        if len(orient) < MIN_ORIENT_MARKS:
            raise _fail(f"at least {MIN_ORIENT_MARKS} orientation marks are needed, got {len(orient)}")
        _check_distinct(orient, "is marked twice", "orient")
        return orient

    @field_validator("targets")
    @classmethod
    def _distinct_targets(cls, targets: list[Target]) -> list[Target]:
        _check_distinct(targets, "has two targets", "targets")
        return targets

    @field_validator("solutions", mode="before")
    @classmethod
    def _solutions_in_range(cls, value: Any) -> Any:
        is_int = isinstance(value, int) and not isinstance(value, bool)
        if is_int and not 1 <= value <= MAX_SOLUTIONS:
            raise _fail(f"must be between 1 and {MAX_SOLUTIONS}, got {_show(value)}")
        return value

    @field_validator("method", mode="before")
    @classmethod
    def _known_method(cls, value: Any) -> Any:
        if value not in METHODS or not isinstance(value, str):
            raise _fail(f"unknown method {_show(value)}; expected {_or_list(METHODS)}")
        return value

    @model_validator(mode="after")
    def _marks_inside_image(self) -> PoseRequest:
        w, h = self.image.width, self.image.height
        for field, mark in self.marks():
            x, y = mark.xy
            if not (0.0 <= x <= w and 0.0 <= y <= h):
                raise _fail(f"({x!r}, {y!r}) is outside the {w}x{h} image", f"{field}.xy")
        return self

    def marks(self) -> list[tuple[str, Mark]]:
        """Every mark with its field name: ``[("orient[0]", Mark), ...,
        ("targets[1].via[0]", Mark), ...]``."""
        out: list[tuple[str, Mark]] = [(f"orient[{i}]", m) for i, m in enumerate(self.orient)]
        for i, target in enumerate(self.targets):
            out.append((f"targets[{i}]", target))
            out.extend((f"targets[{i}].via[{j}]", v) for j, v in enumerate(target.via))
        return out

    @property
    def principal_px(self) -> tuple[float, float]:
        """The principal point in pixels: ``camera.principal_px`` or the image centre."""
        if self.camera.principal_px is not None:
            return self.camera.principal_px
        return (self.image.width / 2.0, self.image.height / 2.0)

    def to_json(self) -> dict[str, Any]:
        """The request as a JSON-ready dict (absent optional fields left out);
        ``parse_request(r.to_json()) == r``."""
        return self.model_dump(mode="json", exclude_none=True)


def _allowed_fields(loc: Sequence[int | str]) -> list[str]:
    """The field names of the model found at ``loc`` (for 'unknown field' hints)."""
    model: Any = PoseRequest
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


# --------------------------------------------------------------------------- parsing


def _reject_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise RequestError("request", f"the key {key!r} appears twice in one JSON object")
        out[key] = value
    return out


def _decode(text: str) -> Any:
    seen: list[str] = []

    def constant(token: str) -> float:
        seen.append(token)
        return float(token)

    try:
        data = json.loads(text, parse_constant=constant, object_pairs_hook=_reject_duplicate_keys)
    except json.JSONDecodeError as exc:
        raise RequestError(
            "request",
            f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}",
        ) from None
    except RecursionError:
        raise RequestError("request", "the JSON text is nested too deeply") from None
    if seen:
        _find_non_finite(data, "")
    return data


def _find_non_finite(value: Any, field: str) -> None:
    """Raises naming the first place a NaN/Infinity token sits (JSON has no such numbers)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise RequestError(
            field or "request",
            f"must be a finite number, got {_show(value)} (JSON has no NaN or Infinity)",
        )
    if isinstance(value, dict):
        for key, item in value.items():
            _find_non_finite(item, _join(field, str(key)))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _find_non_finite(item, _join(field, f"[{i}]"))


def parse_request(source: str | bytes | bytearray | Mapping[str, Any]) -> PoseRequest:
    """Reads a version-1 request from JSON text (``str``/``bytes``) or a decoded object.

    Raises :class:`RequestError` (a ``ValueError``) naming the first offending field;
    never a pydantic ``ValidationError``. A :class:`PoseRequest` is returned unchanged.
    """
    if isinstance(source, PoseRequest):
        return source
    if isinstance(source, (bytes, bytearray)):
        try:
            source = bytes(source).decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise RequestError(
                "request",
                f"the JSON text is not valid UTF-8 (byte {exc.start}: {exc.reason})",
            ) from None
    if isinstance(source, str):
        data: Any = _decode(source)
    elif isinstance(source, Mapping):
        data = source
    else:
        raise RequestError("request", f"expected JSON text or an object, got {type(source).__name__}")
    if not isinstance(data, Mapping):
        raise RequestError("request", f"must be a JSON object, got {_kind(data)}")
    # The version decides how the rest reads, so it is checked before anything else.
    if "version" not in data:
        raise RequestError("version", f"is required; this sketchpose reads version {REQUEST_VERSION}")
    if not _is_supported_version(data["version"]):
        raise RequestError("version", _version_problem(data["version"]))
    try:
        return PoseRequest.model_validate(dict(data))
    except ValidationError as exc:
        raise _from_validation_error(exc) from None
    except RecursionError:
        raise RequestError("request", "is nested too deeply") from None


def check_joints(request: PoseRequest, joints: Iterable[str]) -> None:
    """Checks that every marked joint exists in an actor with these joint names.

    Raises :class:`RequestError` naming the first mark with an unknown joint, with a
    suggestion when a name is close (``"orient[0].joint: unknown joint 'Hip' in actor
    'default'; did you mean 'Hips'?"``).
    """
    names = list(joints)
    known = set(names)
    for field, mark in request.marks():
        if mark.joint not in known:
            close = difflib.get_close_matches(mark.joint, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise RequestError(
                f"{field}.joint",
                f"unknown joint {mark.joint!r} in actor {request.actor!r}{hint}",
            )


# --------------------------------------------------------------------------- responses

_QUAT_TOL = 1e-6


class _Checker:
    """Small helpers for :func:`validate_response`; every failure names its field."""

    @staticmethod
    def fail(field: str, problem: str) -> RequestError:
        return RequestError(field, problem)

    def obj(
        self,
        value: Any,
        field: str,
        required: Iterable[str],
        optional: Iterable[str] = (),
    ) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(field, f"must be an object, got {_kind(value)}")
        required = list(required)
        allowed = set(required) | set(optional)
        for key in required:
            if key not in value:
                raise self.fail(_join(field, key), "is required")
        for key in value:
            if key not in allowed:
                raise self.fail(
                    _join(field, str(key)),
                    f"unknown field (not in response version {RESPONSE_VERSION})",
                )
        return value

    def num(self, value: Any, field: str, *, minimum: float | None = None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(field, f"must be a number, got {_kind(value)}")
        if not math.isfinite(value):
            raise self.fail(field, f"must be a finite number, got {_show(value)}")
        if minimum is not None and value < minimum:
            raise self.fail(field, f"must be >= {minimum:g}, got {_show(value)}")
        return float(value)

    def int_(self, value: Any, field: str, *, minimum: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(field, f"must be an integer, got {_kind(value)} {_show(value)}")
        if value < minimum:
            raise self.fail(field, f"must be >= {minimum}, got {value}")
        return value

    def bool_(self, value: Any, field: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(field, f"must be true or false, got {_kind(value)}")
        return value

    def str_(self, value: Any, field: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(field, f"must be a non-empty string, got {_kind(value)}")
        return value

    def list_(self, value: Any, field: str, *, min_len: int = 0) -> list[Any]:
        if not isinstance(value, (list, tuple)):
            raise self.fail(field, f"must be a list, got {_kind(value)}")
        if len(value) < min_len:
            raise self.fail(field, f"must have at least {min_len} item(s), got {len(value)}")
        return list(value)

    def vec(self, value: Any, field: str, n: int, what: str) -> list[float]:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise self.fail(field, f"must be {what} ({n} numbers), got {_show(value)}")
        return [self.num(v, _join(field, f"[{i}]")) for i, v in enumerate(value)]

    def quat(self, value: Any, field: str) -> list[float]:
        q = self.vec(value, field, 4, "a quaternion [x, y, z, w]")
        norm = math.sqrt(sum(c * c for c in q))
        if abs(norm - 1.0) > _QUAT_TOL:
            raise self.fail(field, f"must be a unit quaternion, its norm is {norm:.9g}")
        return q

    def ranks(self, items: Sequence[Mapping[str, Any]], field: str) -> None:
        """Ranks count 1, 2, ...; solutions that fit the marks as well as the best (within
        1 px or 10 %) come first, least work first, then the others, least work first."""
        best = min((item["error_px"] for item in items), default=0.0)

        def key(item: Mapping[str, Any]) -> tuple[bool, float]:
            return (item["error_px"] > best + max(1.0, 0.1 * best), item["work_j"])

        for i, item in enumerate(items):
            if item["rank"] != i + 1:
                raise self.fail(
                    f"{field}[{i}].rank",
                    f"must be {i + 1} (ranks count 1, 2, ... in order)",
                )
            if i and key(item) < key(items[i - 1]):
                raise self.fail(
                    f"{field}[{i}].work_j",
                    "solutions must be ordered by fit, then by work_j ascending, but "
                    f"{item['work_j']!r} (error {item['error_px']!r} px) comes after "
                    f"{items[i - 1]['work_j']!r} (error {items[i - 1]['error_px']!r} px) of {field}[{i - 1}]",
                )


def _check_orientation(c: _Checker, value: Any, field: str, *, nested: bool) -> Mapping[str, Any]:
    keys = ["camera", "root", "residual_px", "residuals_px"]
    o = c.obj(value, field, keys if nested else [*keys, "alternatives"])
    cam_field = f"{field}.camera"
    model = o["camera"].get("model") if isinstance(o["camera"], Mapping) else None
    perspective = model == "perspective"
    cam = c.obj(
        o["camera"],
        cam_field,
        ["model", "P", "principal_px", "focal_px" if perspective else "scale_px_per_m"],
    )
    if cam["model"] not in CAMERA_MODELS:
        raise c.fail(
            f"{cam_field}.model",
            f"unknown camera model {_show(cam['model'])}; expected {_or_list(CAMERA_MODELS)}",
        )
    rows = c.list_(cam["P"], f"{cam_field}.P")
    if len(rows) != 3:
        raise c.fail(
            f"{cam_field}.P",
            f"must be a 3x4 matrix (3 rows of 4), got {len(rows)} rows",
        )
    p = [c.vec(r, f"{cam_field}.P[{i}]", 4, "a row of P") for i, r in enumerate(rows)]
    if not perspective:
        scale = max(abs(v) for v in p[2])
        if scale == 0 or max(abs(v) for v in p[2][:3]) > 1e-9 * scale:
            raise c.fail(
                f"{cam_field}.P[2]",
                "a weak-perspective camera is affine: the last row must be [0, 0, 0, w], w != 0",
            )
    intrinsic = "focal_px" if perspective else "scale_px_per_m"
    c.num(cam[intrinsic], f"{cam_field}.{intrinsic}")
    if cam[intrinsic] <= 0:
        raise c.fail(f"{cam_field}.{intrinsic}", f"must be > 0, got {_show(cam[intrinsic])}")
    c.vec(cam["principal_px"], f"{cam_field}.principal_px", 2, "[x, y]")
    root = c.obj(o["root"], f"{field}.root", ["rotation", "translation"])
    c.quat(root["rotation"], f"{field}.root.rotation")
    c.vec(root["translation"], f"{field}.root.translation", 3, "[x, y, z]")
    c.num(o["residual_px"], f"{field}.residual_px", minimum=0)
    for i, r in enumerate(c.list_(o["residuals_px"], f"{field}.residuals_px", min_len=1)):
        c.num(r, f"{field}.residuals_px[{i}]", minimum=0)
    if not nested:
        for i, alt in enumerate(c.list_(o["alternatives"], f"{field}.alternatives")):
            alt_field = f"{field}.alternatives[{i}]"
            if isinstance(alt, Mapping) and "alternatives" in alt:
                raise c.fail(f"{alt_field}.alternatives", "an alternative has no alternatives")
            _check_orientation(c, alt, alt_field, nested=True)
    return o


def validate_response(d: Mapping[str, Any], request: PoseRequest | None = None) -> None:
    """Checks that ``d`` has the shape of a version-1 response (docs/request-v1.md).

    Raises :class:`RequestError` (a ``ValueError``) naming the first offending field.
    With ``request``, also checks that the response answers it: one residual per
    orientation mark, at most ``request.solutions`` solutions, one limb per target.
    """
    c = _Checker()
    top = c.obj(d, "response", ["version", "orientation", "solutions", "limbs"])
    version = top["version"]
    if isinstance(version, bool) or version != RESPONSE_VERSION:
        raise c.fail(
            "version",
            f"unsupported response version {_show(version)}; expected {RESPONSE_VERSION}",
        )
    orientation = _check_orientation(c, top["orientation"], "orientation", nested=False)

    limbs = c.list_(top["limbs"], "limbs")
    limb_sizes: dict[str, int] = {}
    for i, limb_value in enumerate(limbs):
        lf = f"limbs[{i}]"
        limb = c.obj(limb_value, lf, ["target", "chain", "solutions"])
        target = c.str_(limb["target"], f"{lf}.target")
        if target in limb_sizes:
            raise c.fail(f"{lf}.target", f"{target!r} appears twice in limbs")
        chain = [
            c.str_(j, f"{lf}.chain[{k}]")
            for k, j in enumerate(c.list_(limb["chain"], f"{lf}.chain", min_len=1))
        ]
        if chain[-1] != target:
            raise c.fail(
                f"{lf}.chain",
                f"must end with the target {target!r}, ends with {chain[-1]!r}",
            )
        sols = c.list_(limb["solutions"], f"{lf}.solutions", min_len=1)
        for k, s in enumerate(sols):
            sf = f"{lf}.solutions[{k}]"
            s = c.obj(
                s,
                sf,
                ["rank", "work_j", "net_potential_j", "error_px", "converged", "iterations", "time_us"],
            )
            c.int_(s["rank"], f"{sf}.rank", minimum=1)
            c.num(s["work_j"], f"{sf}.work_j", minimum=0)
            c.num(s["net_potential_j"], f"{sf}.net_potential_j")
            c.num(s["error_px"], f"{sf}.error_px", minimum=0)
            c.bool_(s["converged"], f"{sf}.converged")
            c.int_(s["iterations"], f"{sf}.iterations", minimum=0)
            c.num(s["time_us"], f"{sf}.time_us", minimum=0)
        c.ranks(sols, f"{lf}.solutions")
        limb_sizes[target] = len(sols)

    solutions = c.list_(top["solutions"], "solutions", min_len=1)
    joint_names: list[str] | None = None
    for i, s_value in enumerate(solutions):
        sf = f"solutions[{i}]"
        s = c.obj(
            s_value,
            sf,
            [
                "rank",
                "work_j",
                "net_potential_j",
                "converged",
                "error_px",
                "iterations",
                "time_us",
                "limbs",
                "joints",
            ],
        )
        c.int_(s["rank"], f"{sf}.rank", minimum=1)
        c.num(s["work_j"], f"{sf}.work_j", minimum=0)
        c.num(s["net_potential_j"], f"{sf}.net_potential_j")
        c.bool_(s["converged"], f"{sf}.converged")
        c.num(s["error_px"], f"{sf}.error_px", minimum=0)
        c.int_(s["iterations"], f"{sf}.iterations", minimum=0)
        c.num(s["time_us"], f"{sf}.time_us", minimum=0)
        chosen = c.obj(s["limbs"], f"{sf}.limbs", limb_sizes)
        for target, rank in chosen.items():
            c.int_(rank, f"{sf}.limbs.{target}", minimum=1)
            if rank > limb_sizes[target]:
                raise c.fail(
                    f"{sf}.limbs.{target}",
                    f"limb rank {rank} but limbs has only {limb_sizes[target]} solution(s) for it",
                )
        joints = s["joints"]
        if not isinstance(joints, Mapping):
            raise c.fail(f"{sf}.joints", f"must be an object, got {_kind(joints)}")
        if not joints:
            raise c.fail(f"{sf}.joints", "must have at least one joint")
        for name, j in joints.items():
            jf = f"{sf}.joints.{name}"
            j = c.obj(j, jf, ["local_rotation", "world_rotation", "position"])
            c.quat(j["local_rotation"], f"{jf}.local_rotation")
            c.quat(j["world_rotation"], f"{jf}.world_rotation")
            c.vec(j["position"], f"{jf}.position", 3, "[x, y, z]")
        names = list(joints)
        if joint_names is None:
            joint_names = names
        elif set(names) != set(joint_names):
            missing = sorted(set(joint_names) ^ set(names))
            raise c.fail(
                f"{sf}.joints",
                f"must name the same joints as solutions[0] (differs in {missing})",
            )
    c.ranks(solutions, "solutions")

    if request is not None:
        n_res = len(orientation["residuals_px"])
        if n_res != len(request.orient):
            raise c.fail(
                "orientation.residuals_px",
                f"has {n_res} residual(s) but the request has {len(request.orient)} orient marks",
            )
        if len(solutions) > request.solutions:
            raise c.fail(
                "solutions",
                f"has {len(solutions)} solutions but the request asked for at most {request.solutions}",
            )
        wanted = [t.joint for t in request.targets]
        if sorted(limb_sizes) != sorted(wanted):
            raise c.fail(
                "limbs",
                f"targets {sorted(limb_sizes)} do not match the request's {sorted(wanted)}",
            )
        if joint_names is not None:
            for field, mark in request.marks():
                if mark.joint not in joint_names:
                    raise c.fail(
                        "solutions[0].joints",
                        f"lacks the marked joint {mark.joint!r} ({field}.joint)",
                    )
