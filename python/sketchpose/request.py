"""The request JSON contract, version 1 (the response's is :mod:`sketchpose.response`).

A *request* says which picture to match and where the user clicked: the image size, the
camera model, at least five orientation marks on the rigid torso, and optional limb
targets (each with optional intermediate "via" marks such as an elbow or a knee).
The command-line tool and the local server share this one schema; see
``docs/request-v1.md`` for the contract in prose.

Conventions: image pixels with the origin at the top-left corner, x to the right and y
down; metres; world +Y up; quaternions ``[x, y, z, w]``.

Use :func:`parse_request` to read a request (JSON text or an already decoded object).
Every problem is reported as one :class:`~sketchpose.errors.RequestError` (or a subclass
such as ``MarkOutsideImageError``) whose ``field`` names the offending value in
``a[2].b`` style and whose ``str()`` is one line, ``"<field>: <problem>"``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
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
from typing_extensions import TypeAliasType

from ._messages import fail, from_validation_error, join_field, kind_of, or_list, show
from .errors import (
    DuplicateJointError,
    InvalidNumberError,
    MarkOutsideImageError,
    RequestError,
    TooFewMarksError,
    did_you_mean,
)

__all__ = [
    "CAMERA_MODELS",
    "MARK_MARGIN",
    "MAX_IMAGE_SIDE_PX",
    "MAX_SOLUTIONS",
    "METHODS",
    "MIN_ORIENT_MARKS",
    "PROPORTIONS",
    "RANK_BY",
    "REQUEST_VERSION",
    "RESPONSE_VERSION",
    "TORSO_MODES",
    "Camera",
    "Image",
    "Mark",
    "Pole",
    "PoseRequest",
    "RequestError",
    "Target",
    "parse_request",
]

REQUEST_VERSION = 1
"""The request version this module reads and writes."""

RESPONSE_VERSION = 1
"""The response version this sketchpose writes."""

MIN_ORIENT_MARKS = 5
"""Fewest orientation marks a request may carry (the paper's five correspondences)."""

MAX_SOLUTIONS = 32
"""Most solutions a request may ask for."""

MAX_IMAGE_SIDE_PX = 1_000_000
"""Widest and tallest image a request may have, pixels (the core's bound, so that the
orientation's squared pixel sums stay meaningful)."""

MARK_MARGIN = 0.5
"""How far outside the image a mark may lie, as a share of its width (left and right) and
its height (above and below), the core's ``MARK_MARGIN``: a half-body photograph's hips
below its frame."""

CameraModel = Literal["weak-perspective", "perspective"]
Method = Literal["posechain", "jacobian", "closest-point", "closest-point-jacobian", "ccd", "fabrik"]
Proportions = Literal["actor", "drawing", "stretch"]
RankBy = Literal["plausibility", "work"]
TorsoMode = Literal["flexible", "rigid"]
CAMERA_MODELS: tuple[str, ...] = get_args(CameraModel)
METHODS: tuple[str, ...] = get_args(Method)
PROPORTIONS: tuple[str, ...] = get_args(Proportions)
RANK_BY: tuple[str, ...] = get_args(RankBy)
TORSO_MODES: tuple[str, ...] = get_args(TorsoMode)


# --------------------------------------------------------------------------- models

# A number: an int or a float, never a string or a boolean; finite (allow_inf_nan=False).
_Finite = Annotated[float, Strict()]
# An integer: never a float (not even 2.0), a string or a boolean.
_Int = Annotated[int, Strict()]
_Name = Annotated[str, Strict(), Field(min_length=1)]
# A named alias (TypeAliasType) so that the JSON schema, and the web app's types, name it.
XY = TypeAliasType("XY", tuple[_Finite, _Finite])

_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class Image(BaseModel):
    """The picture the marks were made on.

    ``width`` and ``height`` (pixels, integers from 1 to ``MAX_IMAGE_SIDE_PX``, a million)
    define the mark coordinate frame: the origin is the top-left corner, x grows to the
    right and y downwards, and a mark must lie in ``[0, width] x [0, height]``. ``path``
    optionally names the picture file (relative paths are relative to the request file);
    it is only used for overlays.
    """

    model_config = _CONFIG

    width: Annotated[_Int, Field(gt=0, le=MAX_IMAGE_SIDE_PX)]
    height: Annotated[_Int, Field(gt=0, le=MAX_IMAGE_SIDE_PX)]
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
        return _known_name(value, CAMERA_MODELS, "camera model")

    @model_validator(mode="after")
    def _focal_matches_model(self) -> Camera:
        if self.model == "perspective":
            if self.focal_px is None:
                raise fail(
                    "is required for the 'perspective' camera model (the focal length in pixels)",
                    "focal_px",
                )
            if self.focal_px <= 0:
                raise fail(f"must be > 0, got {show(self.focal_px)}", "focal_px")
        elif self.focal_px is not None:
            raise fail(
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


class Pole(BaseModel):
    """A pole hint: the pixel ``xy`` (``[x, y]``) of where a limb's middle joint (the
    elbow of an arm, the knee of a leg) points. It sets the limb's swivel about the line
    from its root to its end effector, as a soft goal: the middle joint comes as near the
    mark as the limits allow, and no mark moves (``docs/algorithms.md``)."""

    model_config = _CONFIG

    xy: XY


class Target(Mark):
    """A limb target: the end effector ``joint`` should project onto ``xy``.

    ``via`` lists optional intermediate marks on the same limb (an elbow for a hand, a
    knee for a foot), ordered from the chain root outwards; the upper part of the chain
    is posed onto them first. ``pole`` (:class:`Pole`) optionally says where the limb's
    middle joint points instead; a limb takes a pole or via marks, not both.
    """

    via: list[Mark] = []
    pole: Pole | None = None

    @field_validator("via")
    @classmethod
    def _distinct_via(cls, via: list[Mark]) -> list[Mark]:
        _check_distinct(via, "is marked twice in via", "via")
        return via

    @model_validator(mode="after")
    def _via_is_not_target(self) -> Target:
        for i, mark in enumerate(self.via):
            if mark.joint == self.joint:
                raise fail(
                    f"{mark.joint!r} is the target itself; a via mark must be a joint above it",
                    f"via[{i}].joint",
                )
        return self

    @model_validator(mode="after")
    def _pole_or_via(self) -> Target:
        # The core refuses it too; the contract needs no actor to tell.
        if self.pole is not None and self.via:
            raise fail(
                "the via marks already set the limb's swivel; give a pole or via marks, not both", "pole"
            )
        return self


def _known_name(value: Any, known: Sequence[str], what: str) -> Any:
    """``value`` when it is one of the names ``known``; otherwise the error, with the "did you
    mean" line for a name, or the choices for anything that is not one."""
    if isinstance(value, str) and value in known:
        return value
    if isinstance(value, str):
        raise fail(did_you_mean(value[:60], known, what))
    raise fail(f"unknown {what} {show(value)}; expected {or_list(known)}")


def _check_distinct(marks: Sequence[Mark], what: str, name: str) -> None:
    seen: dict[str, int] = {}
    for i, mark in enumerate(marks):
        if mark.joint in seen:
            also = f"{name}[{seen[mark.joint]}]"
            raise fail(f"{mark.joint!r} {what} (also {also})", f"[{i}].joint", DuplicateJointError)
        seen[mark.joint] = i


def _is_supported_version(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value == REQUEST_VERSION


def _version_problem(value: Any) -> str:
    return f"unsupported version {show(value)}; this sketchpose reads version {REQUEST_VERSION}"


class PoseRequest(BaseModel):
    """A request to orient and pose an actor to match a picture (version 1).

    Fields: ``version`` (must be 1), ``actor`` (``"default"`` or the path of a ``.bvh``,
    ``.glb`` or ``.gltf`` rig; the CLI reads it relative to the request file), ``image``
    (:class:`Image`), ``camera`` (:class:`Camera`), ``orient`` (at least five :class:`Mark`
    on rigid torso joints, distinct), ``targets`` (:class:`Target` list, distinct joints,
    each with optional via marks or a pole hint), ``solutions`` (1..32, how many
    alternatives to return), ``method`` (``"posechain"``, or a baseline of ``METHODS``, see
    ``docs/methods.md``) and ``proportions`` (``"actor"``: the actor's bone lengths;
    ``"drawing"``: limb bones rescaled to the drawn lengths; ``"stretch"``: limb bones only
    lengthened, up to 1.4x, to reach marks beyond the actor's reach; unset: ``"drawing"`` under a
    weak-perspective camera, ``"actor"`` under a perspective one, see
    :meth:`proportions_used`) and ``rank_by`` (``"plausibility"``, the default: work plus
    balance, self-intersection and joint comfort; or ``"work"``, the paper's ranking) and
    ``torso`` (``"flexible"``, the default: the spine and clavicles bend onto the torso
    marks within their limits, in the picture plane with drawn proportions; ``"rigid"``: the
    rest-pose torso, the paper's) and ``face`` (:class:`Mark` list, distinct: the nose,
    eyes and ears, ``Nose``, ``LeftEye``, ``RightEye``, ``LeftEar``, ``RightEar``, which
    the head turns to face after the limbs are posed; an actor with a head role gets the
    sites when it lacks them, ``docs/algorithms.md``, "Face marks").
    Every mark, pole hints included, must lie inside the image or within ``MARK_MARGIN``
    (half the image's width and height) outside it.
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
    proportions: Proportions | None = None
    rank_by: RankBy = "plausibility"
    torso: TorsoMode = "flexible"
    face: list[Mark] = []

    @field_validator("version", mode="before")
    @classmethod
    def _supported_version(cls, value: Any) -> Any:
        if not _is_supported_version(value):
            raise fail(_version_problem(value))
        return value

    @field_validator("orient")
    @classmethod
    def _enough_distinct_marks(cls, orient: list[Mark]) -> list[Mark]:
        if len(orient) < MIN_ORIENT_MARKS:
            raise fail(
                f"at least {MIN_ORIENT_MARKS} orientation marks are needed, got {len(orient)}",
                kind=TooFewMarksError,
            )
        _check_distinct(orient, "is marked twice", "orient")
        return orient

    @field_validator("targets")
    @classmethod
    def _distinct_targets(cls, targets: list[Target]) -> list[Target]:
        _check_distinct(targets, "has two targets", "targets")
        return targets

    @field_validator("face")
    @classmethod
    def _distinct_face(cls, face: list[Mark]) -> list[Mark]:
        _check_distinct(face, "is marked twice", "face")
        return face

    @field_validator("solutions", mode="before")
    @classmethod
    def _solutions_in_range(cls, value: Any) -> Any:
        is_int = isinstance(value, int) and not isinstance(value, bool)
        if is_int and not 1 <= value <= MAX_SOLUTIONS:
            raise fail(f"must be between 1 and {MAX_SOLUTIONS}, got {show(value)}")
        return value

    @field_validator("method", mode="before")
    @classmethod
    def _known_method(cls, value: Any) -> Any:
        return _known_name(value, METHODS, "method")

    @field_validator("proportions", mode="before")
    @classmethod
    def _known_proportions(cls, value: Any) -> Any:
        return None if value is None else _known_name(value, PROPORTIONS, "proportions")

    def proportions_used(self) -> Proportions:
        """``proportions``, or its default: a weak-perspective picture is taken to be a
        drawing (drawn proportions), a perspective one a photograph (the actor's)."""
        if self.proportions is not None:
            return self.proportions
        return "drawing" if self.camera.model == "weak-perspective" else "actor"

    @field_validator("rank_by", mode="before")
    @classmethod
    def _known_ranking(cls, value: Any) -> Any:
        return _known_name(value, RANK_BY, "ranking")

    @field_validator("torso", mode="before")
    @classmethod
    def _known_torso(cls, value: Any) -> Any:
        return _known_name(value, TORSO_MODES, "torso mode")

    @model_validator(mode="after")
    def _marks_inside_image(self) -> PoseRequest:
        w, h = self.image.width, self.image.height
        mx, my = w * MARK_MARGIN, h * MARK_MARGIN
        poles = [(f"targets[{i}].pole", t.pole) for i, t in enumerate(self.targets) if t.pole is not None]
        for field, mark in [*self.marks(), *poles]:
            x, y = mark.xy
            if not (-mx <= x <= w + mx and -my <= y <= h + my):
                raise fail(
                    f"({x!r}, {y!r}) is outside the {w}x{h} image and its margin (half its width and "
                    "height on each side)",
                    f"{field}.xy",
                    MarkOutsideImageError,
                )
        return self

    def marks(self) -> list[tuple[str, Mark]]:
        """Every mark with its field name: ``[("orient[0]", Mark), ...,
        ("targets[1].via[0]", Mark), ...]``."""
        out: list[tuple[str, Mark]] = [(f"orient[{i}]", m) for i, m in enumerate(self.orient)]
        for i, target in enumerate(self.targets):
            out.append((f"targets[{i}]", target))
            out.extend((f"targets[{i}].via[{j}]", v) for j, v in enumerate(target.via))
        out.extend((f"face[{i}]", m) for i, m in enumerate(self.face))
        return out

    def to_json(self) -> dict[str, Any]:
        """The request as a JSON-ready dict (absent optional fields left out);
        ``parse_request(r.to_json()) == r``."""
        return self.model_dump(mode="json", exclude_none=True)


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
    except RequestError:  # a key twice, found by the hook
        raise
    except ValueError as exc:  # an integer of more digits than Python converts (4300)
        raise RequestError("request", f"malformed JSON: {str(exc).split(';')[0]}") from None
    if seen:
        _find_non_finite(data, "")
    return data


def _find_non_finite(value: Any, field: str) -> None:
    """Raises naming the first place a NaN/Infinity token sits (JSON has no such numbers)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise InvalidNumberError(
            field or "request",
            f"must be a finite number, got {show(value)} (JSON has no NaN or Infinity)",
        )
    if isinstance(value, dict):
        for key, item in value.items():
            _find_non_finite(item, join_field(field, str(key)))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _find_non_finite(item, join_field(field, f"[{i}]"))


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
        raise RequestError("request", f"must be a JSON object, got {kind_of(data)}")
    # The version decides how the rest reads, so it is checked before anything else.
    if "version" not in data:
        raise RequestError("version", f"is required; this sketchpose reads version {REQUEST_VERSION}")
    if not _is_supported_version(data["version"]):
        raise RequestError("version", _version_problem(data["version"]))
    try:
        return PoseRequest.model_validate(dict(data))
    except ValidationError as exc:
        raise from_validation_error(PoseRequest, exc) from None
    except RecursionError:
        raise RequestError("request", "is nested too deeply") from None
