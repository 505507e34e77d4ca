"""The files of one posed request, as ``sketchpose pose`` writes them, and what a request
file names: its picture and its actor.

``sketchpose pose`` and ``sketchpose batch`` (each item) share this one code path: read
the request, find its actor and picture beside it, pose, and :func:`write_outputs`.
Nothing heavy is imported until a function needs it, so the command line starts quickly.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .actors.face import FACE_SITES
from .errors import InputError

if TYPE_CHECKING:
    from .actor import Actor
    from .detect import Marks
    from .request import PoseRequest
    from .result import PoseResult

__all__ = [
    "MAX_IMAGE_BYTES",
    "SET_NAMES",
    "actor_for",
    "image_for",
    "in_output_set",
    "output_names",
    "photo_into",
    "pose_into",
    "read_request",
    "write_outputs",
]

MAX_IMAGE_BYTES = 100 * 10**6
"""The largest picture ``image.path`` may name."""

SET_NAMES = ("result.json", "overlay.png", "views.png")
"""The names of an output set: these, and ``pose.<format>`` for each format asked for."""


def in_output_set(name: str) -> bool:
    """Whether ``name`` belongs to an output set (``pose.<format>`` for a known format)."""
    if name in SET_NAMES:
        return True
    if not name.startswith("pose."):
        return False
    # The formats are read only for a pose.* name: `pose` without --format loads no rigs.
    from .rigs.export import FORMATS

    return name[len("pose.") :] in FORMATS


def output_names(formats: Sequence[str] = ()) -> list[str]:
    """The files that one set holds, with ``pose.<fmt>`` for each of ``formats``."""
    return [*SET_NAMES, *(f"pose.{fmt}" for fmt in formats)]


def _bone_parents(actor: Actor) -> list[int | None]:
    """Each joint's parent, as the skeleton is drawn: a face site (a mark's point on the
    head, ``actors/face.py``) hangs from nothing, so it shows as a point, not a bone."""
    return [None if n in FACE_SITES else p for n, p in zip(actor.names, actor.parents, strict=True)]


def _bones_px(result: PoseResult, actor: Actor, rank: int = 0) -> list[tuple[list[float], list[float]]]:
    pixels = result.orientation.project(result.solutions[rank].positions)
    parents = _bone_parents(actor)
    return [(pixels[p].tolist(), pixels[i].tolist()) for i, p in enumerate(parents) if p is not None]


# The body's capsules: half-widths (metres, for the default actor's 1.75 m) of a torso bone,
# of a bone from the torso into a limb (the hips, the clavicles), and a limb's as a share of
# its length within bounds; the head continues the neck.
_TORSO_R_M = 0.12
_ROOT_R_M = 0.08
_LIMB_R = (0.2, 0.035, 0.065)
_HEAD_R_M, _HEAD_LENGTH_M = 0.095, 0.17
_JOINT_SPAN_M = 1.554
"""The default actor's rest height from its toes' joints to its head joint."""


def _body_px(result: PoseResult, actor: Actor, rank: int = 0) -> list[tuple[list[float], list[float], float]]:
    """The body's silhouette as capsules along the projected bones (image pixels), sized like
    the web page's mannequin; a perspective camera's pixels per metre at each bone's depth."""
    import numpy as np

    o = result.orientation
    positions = result.solutions[rank].positions
    pixels = o.project(positions)
    rest = actor.rest_positions()
    k = float(np.ptp(rest[:, 1])) / _JOINT_SPAN_M
    torso = [bool(j["torso"]) for j in actor.joints]
    parents = _bone_parents(actor)
    children = {p for p in parents if p is not None}

    def px_per_m(at: np.ndarray) -> float:
        return (
            o.scale_px_per_m if o.scale_px_per_m is not None else float(o.focal_px or 0) / max(-at[2], 1e-6)
        )

    out = []
    for i, p in enumerate(parents):
        if p is None:
            continue
        length = float(np.linalg.norm(positions[i] - positions[p]))
        share, least, most = _LIMB_R
        r = (
            _TORSO_R_M
            if torso[p] and torso[i]
            else _ROOT_R_M
            if torso[p]
            else min(max(share * length, least), most)
        )
        mid = (positions[i] + positions[p]) / 2
        out.append((pixels[p].tolist(), pixels[i].tolist(), r * k * px_per_m(mid)))
        if actor.names[i] == "Head" and i not in children and length > 0:
            top = positions[i] + (positions[i] - positions[p]) / length * _HEAD_LENGTH_M * k
            end = o.project(top[None])[0]
            out.append((pixels[i].tolist(), end.tolist(), _HEAD_R_M * k * px_per_m(positions[i])))
    return out


def _marks(req: PoseRequest) -> list[dict[str, Any]]:
    marks = [{"joint": m.joint, "xy": tuple(m.xy), "kind": "orient"} for m in req.orient]
    for t in req.targets:
        marks.append({"joint": t.joint, "xy": tuple(t.xy), "kind": "target"})
        marks.extend({"joint": v.joint, "xy": tuple(v.xy), "kind": "via"} for v in t.via)
    return marks


def write_outputs(
    result: PoseResult,
    req: PoseRequest,
    actor: Actor,
    out: Path,
    image: Path | None,
    formats: Sequence[str] = (),
) -> list[Path]:
    """Writes result.json, overlay.png, views.png and ``pose.<fmt>`` for each of
    ``formats`` (the best solution) into ``out`` as one set: a reader of ``out`` sees the
    old set or the new one, whole, never a mix (files of an older set that this one lacks
    go with it). Returns the paths.

    The set is rendered into a fresh folder beside ``out`` and the two folders are swapped
    in one step (see :func:`atomic.atomic_folder`): ``out/overlay.png`` stays a plain file
    that any tool copies, and ``out`` holds nothing else; a versioned folder behind
    symbolic links or a manifest would put hidden entries and links in front of users.
    """
    from . import render
    from .atomic import atomic_folder, write_json_atomic

    if out.exists() and not out.is_dir():
        raise InputError("output", f"{out} is a file, not a folder")
    names = output_names(formats)
    for name in names:  # never swap away, nor over, a folder that the user made
        if (out / name).is_dir() and not (out / name).is_symlink():
            raise InputError("output", f"{out / name} is a folder, not a file; remove it or choose another")
    with atomic_folder(out, in_output_set) as scratch:
        write_json_atomic(scratch / "result.json", result.to_json())
        best = result.solutions[0]
        render.overlay_png(
            scratch / "overlay.png",
            width=req.image.width,
            height=req.image.height,
            image_path=image,
            marks=_marks(req),
            bones_px=_bones_px(result, actor),
            body_px=_body_px(result, actor),
            title=f"solution 1 of {len(result.solutions)}: work {best.work_j:.1f} J, "
            f"error {best.error_px:.1f} px",
        )
        render.views_png(
            scratch / "views.png",
            positions=best.positions,
            parents=_bone_parents(actor),
            names=actor.names,
            title="posed actor (solution 1)",
        )
        if formats:  # the writers load SciPy: only when a pose file is asked for
            from .rigs.export import Posed, write_pose

            for fmt in formats:
                write_pose(actor, Posed.from_solution(best, result.bone_scales), scratch / f"pose.{fmt}", fmt)
    return [out / name for name in names]


def read_request(path: Path) -> PoseRequest:
    """The request in the file ``path``; ``InputError`` (field ``request``) when it cannot be read."""
    from .request import parse_request

    try:
        text = path.read_bytes()
    except OSError as e:
        raise InputError("request", f"cannot read {path}: {e.strerror}") from None
    return parse_request(text)


def image_for(req: PoseRequest, base: Path, outside_ok: bool = False) -> Path | None:
    """The request's picture: inside the request file's folder (after resolving links)
    unless ``outside_ok``, and a regular file of at most ``MAX_IMAGE_BYTES``, all checked
    before it is opened: a request file cannot make the CLI read any file of the user's."""
    from .local_file import NotLocal, local_file

    if req.image.path is None:
        return None
    try:
        return local_file(
            base, req.image.path, limit=MAX_IMAGE_BYTES, outside_ok=outside_ok, how="--allow-image-outside"
        )
    except NotLocal as e:
        raise InputError("image.path", str(e)) from None


def actor_for(req: PoseRequest, base: Path, *, unit: str | None = None, roles: str | None = None) -> Actor:
    """The request's actor; a rig file's path is relative to the request file. ``unit`` and
    ``roles`` (a role mapping file, ``--roles``) are for a rig file."""
    from .actor import Actor

    if req.actor == "default":
        if roles is not None or unit is not None:
            raise InputError(
                "roles" if roles else "unit", "given for a rig file, but the request poses the default actor"
            )
        return Actor.default()
    path = Path(req.actor)
    return Actor.load(path if path.is_absolute() else base / path, unit=unit, roles=roles)


def pose_into(
    req: PoseRequest,
    base: Path,
    out: Path,
    actor: Actor | None = None,
    formats: Sequence[str] = (),
    image_outside_ok: bool = False,
) -> tuple[PoseResult, list[Path]]:
    """Poses ``req`` (its files relative to ``base``) and writes its set into ``out``:
    what ``sketchpose pose`` does. Returns the result and the paths written."""
    from .api import pose

    actor = actor or actor_for(req, base)
    image = image_for(req, base, image_outside_ok)
    result = pose(actor, req)
    return result, write_outputs(result, req, actor, out, image, formats)


def photo_into(
    image: Path,
    out: Path,
    actor: str | None = None,
    formats: Sequence[str] = (),
    *,
    kind: str = "photo",
    person: int | None = None,
) -> tuple[PoseResult, list[Path], Marks]:
    """Finds the person in ``image`` (:func:`sketchpose.detect`), poses ``actor`` (a rig
    file's path; ``None``, the default actor) to the marks and writes the set into
    ``out``: what ``sketchpose photo`` does. Returns the result, the paths written and the
    marks (their ``notes`` say what was left out). Raises ``InputError``: the detector's
    (``image``, ``person``, the extra missing), or ``orient`` when fewer than five torso
    marks are found."""
    from .actor import Actor
    from .api import pose
    from .detect import detect, with_face_sites
    from .request import parse_request

    posed = Actor.load(actor) if actor else Actor.default()
    marks = detect(image, kind=kind, person=person, actor=posed)
    if len(marks.orient) < 5:
        found = ", ".join(m.joint for m in marks.orient) or "none"
        raise InputError(
            "orient",
            f"{len(marks.orient)} torso marks found ({found}); the orientation needs 5: the photo shows "
            "too little of the torso (run sketchpose detect, add the missing marks and use sketchpose pose)",
        )
    if marks.face_sites:
        posed = with_face_sites(posed)
    req = parse_request(marks.request(actor=actor or "default", image_path=str(image)))
    result = pose(posed, req)
    return result, write_outputs(result, req, posed, out, image, formats), marks
