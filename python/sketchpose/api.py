"""The Python API: orient an actor to torso marks and pose its limbs, with typed results.

``pose(actor, request).to_json()`` is exactly what ``sketchpose pose`` writes as
``result.json`` (``docs/request-v1.md``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from . import _native
from .actor import Actor
from .errors import InputError
from .request import PoseRequest, parse_request
from .result import Orientation, PoseResult, from_native

__all__ = ["native_request", "orient", "pose", "pose_frames"]

_MAX_VIEW = 64
"""A bound on ``view`` checked before solving (the marks give at most a few views), so
that no integer too large for the core reaches it."""


def _joint(actor: Actor, name: str, field: str, i: int) -> int:
    """``actor.index(name, f"{field}[{i}].joint")``, the field formatted only on failure:
    formatting it for every mark cost more than the lookups."""
    index = actor._index.get(name)
    return actor.index(name, f"{field}[{i}].joint") if index is None else index


def _marks(actor: Actor, marks: Sequence[Any], field: str) -> list[tuple[int, float, float]]:
    return [(_joint(actor, m.joint, field, i), float(m.xy[0]), float(m.xy[1])) for i, m in enumerate(marks)]


def pose(
    actor: Actor, request: PoseRequest | Mapping[str, Any] | str | bytes, *, view: int = 0
) -> PoseResult:
    """Orient ``actor`` to the request's torso marks and pose every target's limb.

    ``request`` is a parsed ``PoseRequest`` or anything ``parse_request`` reads (a dict,
    JSON text). Raises an ``InputError`` subclass naming the field for bad input; a limb
    that cannot reach its mark is a solution with ``converged == False``, not an error.
    ``view`` 0 poses in the orientation sketchpose chooses; ``k > 0`` in its ``k``-th
    alternative (1: the depth-mirrored one), whose place in ``alternatives`` the chosen
    one then takes. A view past the last raises ``InputError`` with field ``view``.

    >>> import sketchpose as sp
    >>> result = sp.pose(sp.Actor.default(), sp.demo_request())
    >>> [limb.target for limb in result.limbs]
    ['RightHand', 'LeftHand', 'RightFoot', 'LeftFoot']
    >>> best = result.solutions[0]
    >>> best.rank, best.plausibility.score_j <= result.solutions[-1].plausibility.score_j
    (1, True)
    >>> sp.pose(sp.Actor.default(), sp.demo_request(), view=9)
    Traceback (most recent call last):
    ...
    sketchpose.errors.InputError: view: no view 9; these marks give 2 (0 to 1)
    """
    req = request if isinstance(request, PoseRequest) else parse_request(request)
    if not (isinstance(view, int) and 0 <= view <= _MAX_VIEW):
        raise InputError("view", f"must be an integer from 0 to {_MAX_VIEW}, got {view!r:.40}")
    posed = _with_face_sites(actor, [req])
    raw = _native.solve(posed.skeleton, **native_request(posed, req), view=view)
    if view > len(raw["alternatives"]):
        views = 1 + len(raw["alternatives"])
        raise InputError("view", f"no view {view}; these marks give {views} (0 to {views - 1})")
    return from_native(actor.names, _own_joints(raw, len(actor)), req.proportions_used(), req.rank_by)


def _with_face_sites(actor: Actor, requests: Sequence[PoseRequest]) -> Actor:
    """``actor``, or with the face sites on its head when a request's face marks name
    sites it lacks (``Actor.with_face_sites``): the solve's joints, not the answer's."""
    lacking = any(m.joint not in actor._index for r in requests for m in r.face)
    return actor.with_face_sites("head") if lacking else actor


def _own_joints(raw: dict[str, Any], n: int) -> dict[str, Any]:
    """``raw`` with its solutions' arrays cut to the actor's own ``n`` joints (the face
    sites that ``_with_face_sites`` added come after them)."""
    for s in raw["solutions"]:
        for key in ("local_rotations", "world_rotations", "positions"):
            s[key] = s[key][:n]
    return raw


def native_request(
    actor: Actor, req: PoseRequest, marks: Sequence[tuple[float, float]] | None = None
) -> dict[str, Any]:
    """``_native.solve``'s keywords for ``req`` (``view`` left out). ``marks``, where given,
    replace the request's marks' pixels, in the order orient, then each target followed by
    its via marks (a sequence's smoothed marks, without building requests again)."""
    camera = req.camera
    if marks is None:
        orient = _marks(actor, req.orient, "orient")
        targets = [
            (
                _joint(actor, t.joint, "targets", i),
                float(t.xy[0]),
                float(t.xy[1]),
                _marks(actor, t.via, f"targets[{i}].via"),
                None if t.pole is None else (float(t.pole.xy[0]), float(t.pole.xy[1])),
            )
            for i, t in enumerate(req.targets)
        ]
    else:
        xy = iter(marks)
        orient = [(_joint(actor, m.joint, "orient", i), *next(xy)) for i, m in enumerate(req.orient)]
        targets = []
        for i, t in enumerate(req.targets):
            x, y = next(xy)
            via = [(_joint(actor, v.joint, f"targets[{i}].via", k), *next(xy)) for k, v in enumerate(t.via)]
            pole = None if t.pole is None else (float(t.pole.xy[0]), float(t.pole.xy[1]))
            targets.append((_joint(actor, t.joint, "targets", i), x, y, via, pole))
    return {
        "image_size": (float(req.image.width), float(req.image.height)),
        "orient": orient,
        "targets": targets,
        "face": _marks(actor, req.face, "face"),
        "camera": camera.model,
        "focal_px": camera.focal_px,
        "principal_px": None if camera.principal_px is None else tuple(camera.principal_px),
        "solutions": req.solutions,
        "method": req.method,
        "rank_by": req.rank_by,
        "torso": req.torso,
        "proportions": req.proportions_used(),
    }


def pose_frames(
    actor: Actor,
    requests: Sequence[PoseRequest],
    marks: Sequence[Sequence[tuple[float, float]] | None] | None = None,
    *,
    views: int = 1,
    workers: int = 1,
) -> list[list[PoseResult]]:
    """``pose`` of every request in the views ``0`` to ``views - 1`` (fewer where its marks
    give fewer), the orientation found once per request, on ``workers`` threads (the core
    runs without the GIL). ``marks[k]``, where given, replaces request ``k``'s pixels (see
    ``native_request``). Raises the first failing request's ``InputError``.

    >>> import sketchpose as sp
    >>> actor, req = sp.Actor.default(), sp.parse_request(sp.demo_request())
    >>> [[r.orientation.residual_px for r in views] for views in pose_frames(actor, [req], views=2)] == [
    ...     [sp.pose(actor, req).orientation.residual_px, sp.pose(actor, req, view=1).orientation.residual_px]
    ... ]
    True
    """
    if not (isinstance(views, int) and 1 <= views <= _MAX_VIEW):
        raise InputError("views", f"must be an integer from 1 to {_MAX_VIEW}, got {views!r:.40}")
    given = marks if marks is not None else [None] * len(requests)
    posed = _with_face_sites(actor, requests)
    raws = _native.solve_frames(
        posed.skeleton,
        [native_request(posed, r, m) for r, m in zip(requests, given, strict=True)],
        views=views,
        workers=workers,
    )
    n = len(actor)
    return [
        [from_native(actor.names, _own_joints(raw, n), r.proportions_used(), r.rank_by) for raw in answers]
        for r, answers in zip(requests, raws, strict=True)
    ]


def orient(
    actor: Actor,
    marks: Mapping[str, tuple[float, float]],
    *,
    image_size: tuple[int, int],
    camera: str = "weak-perspective",
    focal_px: float | None = None,
) -> list[Orientation]:
    """Orientation hypotheses for torso ``marks`` (joint name -> pixel), the chosen one
    first, then its alternatives (the depth-mirrored view among them).

    The marks of the rest pose seen from the front, 200 px per metre, give back that
    view: no rotation, a residual of zero and a scale of 200.

    >>> import numpy as np, sketchpose as sp
    >>> actor = sp.Actor.default()
    >>> torso = ["Hips", "Spine1", "Neck", "LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg"]
    >>> rest = actor.rest_positions()
    >>> marks = {j: (500 + 200 * rest[actor.index(j)][0], 500 - 200 * rest[actor.index(j)][1]) for j in torso}
    >>> views = sp.orient(actor, marks, image_size=(1000, 1000))
    >>> chosen = views[0]
    >>> round(chosen.residual_px, 6), round(chosen.scale_px_per_m, 3)
    (0.0, 200.0)
    >>> bool(np.allclose(abs(chosen.rotation[3]), 1.0))
    True
    """
    req: dict[str, Any] = {
        "version": 1,
        "image": {"width": image_size[0], "height": image_size[1]},
        "camera": {"model": camera} | ({} if focal_px is None else {"focal_px": focal_px}),
        "orient": [{"joint": j, "xy": list(xy)} for j, xy in marks.items()],
        "solutions": 1,
    }
    result = pose(actor, req)
    return [result.orientation, *result.alternatives]
