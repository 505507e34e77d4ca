"""``sketchpose eval marks``: detected marks against annotated joints.

Per character: each of the 14 joints' pixel error, PCK@0.1 and PCK@0.2 of the **torso
size** (the mean of the annotation's two torso diagonals, left shoulder to right hip and
right shoulder to left hip: the torso-diameter convention of FLIC and LSP, made symmetric
so that it does not depend on which side is which), the left/right swaps (a pair of
joints, such as the two hands, is swapped when each detected one lies nearer the other
side's annotation, by the sum of the two distances), and the end-to-end reprojection: the
default actor posed to the detected marks, its joints projected, against the annotation.
A joint the detector left out counts as a miss. Times are the detector's, with the
skeleton's matching apart for drawings.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..detect.marks import Marks
from ..errors import InputError
from .drawings import JOINTS, Character

__all__ = ["KINDS", "PAIRS", "CharacterResult", "evaluate_marks", "write_marks_report"]

KINDS = ("drawing", "photo")
PAIRS = tuple((f"Left{j}", f"Right{j}") for j in ("Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot"))
REPORT_NAMES = ("report.md", "results.json", "overlays")


@dataclass
class CharacterResult:
    """One character's numbers (pixels unless named otherwise); ``error`` is the detector's
    one line when it found nothing, and then the rest is empty."""

    name: str
    kind: str
    error: str | None = None
    torso_px: float = 0.0
    marks_px: dict[str, tuple[float, float]] = field(default_factory=dict)
    joint_px: dict[str, float | None] = field(default_factory=dict)
    pck_10: float = 0.0
    pck_20: float = 0.0
    swaps: int = 0
    pairs: int = 0
    confidence: float | None = None
    seconds: float = 0.0
    matching_seconds: float | None = None
    reprojection_px: dict[str, float] = field(default_factory=dict)
    reprojection_pck_20: float | None = None


def torso_size(joints: dict[str, tuple[float, float]]) -> float:
    """The mean of the two torso diagonals (see the module's doc)."""
    p = {k: np.asarray(v) for k, v in joints.items()}
    return float(
        (np.linalg.norm(p["LeftArm"] - p["RightUpLeg"]) + np.linalg.norm(p["RightArm"] - p["LeftUpLeg"])) / 2
    )


def _points(marks: Marks) -> dict[str, tuple[float, float]]:
    out = {m.joint: m.xy for m in marks.orient}
    for t in marks.targets:
        out[t.joint] = t.xy
        out.update({v.joint: v.xy for v in t.via})
    return out


def _swaps(found: dict[str, tuple[float, float]], truth: dict[str, tuple[float, float]]) -> tuple[int, int]:
    swapped = pairs = 0
    for left, right in PAIRS:
        if not {left, right} <= found.keys() or not {left, right} <= truth.keys():
            continue
        fl, fr, tl, tr = (np.asarray(x) for x in (found[left], found[right], truth[left], truth[right]))
        pairs += 1
        swapped += bool(
            np.linalg.norm(fl - tr) + np.linalg.norm(fr - tl)
            < np.linalg.norm(fl - tl) + np.linalg.norm(fr - tr)
        )
    return swapped, pairs


def _detect(ch: Character, kind: str) -> tuple[Marks, float, float | None, float | None]:
    """The marks, the detector's seconds, the matching's and the match's confidence."""
    from ..actor import Actor
    from ..detect import detect, read_rgb

    if kind == "drawing":
        from ..detect.drawing import find

        t = time.perf_counter()
        found = find(read_rgb(ch.image), Actor.default())
        return found.marks, time.perf_counter() - t, found.seconds.matching, found.match.confidence
    t = time.perf_counter()
    marks = detect(ch.image, kind="photo")
    return marks, time.perf_counter() - t, None, None


def _reprojection(marks: Marks, truth: dict[str, tuple[float, float]]) -> dict[str, float]:
    """Each annotated joint's distance from the default actor's, posed to ``marks``'s request
    (stretched proportions: on char1 and char3 it reprojects at 86 % and 79 % PCK@0.2, the
    drawn proportions at 71 % and 50 %) and projected."""
    from ..actor import Actor
    from ..api import pose
    from ..request import parse_request

    actor = Actor.default()
    result = pose(actor, parse_request(marks.request()))
    best = result.solutions[0]
    px = result.orientation.project(best.positions)
    return {j: float(np.linalg.norm(px[actor.index(j)] - truth[j])) for j in truth if j in actor.names}


def evaluate_marks(
    characters: list[Character], kind: str = "drawing", progress: Callable[[str], None] | None = None
) -> list[CharacterResult]:
    """Each character's ``CharacterResult`` with marks from the ``kind`` detector."""
    if kind not in KINDS:
        raise InputError("kind", f"is one of {', '.join(KINDS)}, got {kind!r}")
    out = []
    for ch in characters:
        r = CharacterResult(ch.name, kind)
        if not {"LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg"} <= ch.joints.keys():
            r.error = "not compared: its annotation has no humanoid shoulders and hips (no torso size)"
            out.append(r)
            continue
        r.torso_px = torso_size(ch.joints)
        try:
            marks, r.seconds, r.matching_seconds, r.confidence = _detect(ch, kind)
        except InputError as e:
            r.error = str(e)
            out.append(r)
            continue
        found = _points(marks)
        r.marks_px = found
        errors = {
            j: (float(np.linalg.norm(np.asarray(found[j]) - ch.joints[j])) if j in found else None)
            for j in JOINTS
            if j in ch.joints
        }
        r.joint_px = errors
        norm = [e / r.torso_px if e is not None else np.inf for e in errors.values()]
        r.pck_10 = float(np.mean([n <= 0.1 for n in norm]))
        r.pck_20 = float(np.mean([n <= 0.2 for n in norm]))
        r.swaps, r.pairs = _swaps(found, ch.joints)
        if len(marks.orient) >= 5:
            r.reprojection_px = _reprojection(marks, ch.joints)
            r.reprojection_pck_20 = float(
                np.mean([e / r.torso_px <= 0.2 for e in r.reprojection_px.values()])
            )
        if progress:
            progress(f"{ch.name}: PCK@0.2 {r.pck_20:.0%}")
        out.append(r)
    return out


def _table(results: list[CharacterResult]) -> str:
    rows = [
        "| character | kind | PCK@0.1 | PCK@0.2 | mean error (px) | torso (px) | L/R swaps | confidence "
        "| detect (ms) | matching (ms) | reprojection PCK@0.2 |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        if r.error:
            rows.append(f"| {r.name} | {r.kind} | - | - | - | - | - | - | - | - | {r.error} |")
            continue
        errs = [e for e in r.joint_px.values() if e is not None]
        confidence = "-" if r.confidence is None else f"{r.confidence:.2f}"
        matching = "-" if r.matching_seconds is None else f"{r.matching_seconds * 1000:.0f}"
        reprojection = "-" if r.reprojection_pck_20 is None else f"{r.reprojection_pck_20:.0%}"
        rows.append(
            f"| {r.name} | {r.kind} | {r.pck_10:.0%} | {r.pck_20:.0%} | {np.mean(errs):.1f} "
            f"| {r.torso_px:.0f} | {r.swaps}/{r.pairs} | {confidence} | {r.seconds * 1000:.0f} | {matching} "
            f"| {reprojection} |"
        )
    return "\n".join(rows)


def _joints_table(results: list[CharacterResult]) -> str:
    ok = [r for r in results if not r.error]
    rows = ["| joint | " + " | ".join(r.name for r in ok) + " |", "|---|" + "---|" * len(ok)]
    for j in JOINTS:
        cells = []
        for r in ok:
            e = r.joint_px.get(j)
            cells.append("missed" if e is None else f"{e:.0f} ({e / r.torso_px:.2f})")
        rows.append(f"| {j} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def _overlay(ch: Character, result: CharacterResult, path: Path) -> None:
    from PIL import Image, ImageDraw

    from ..atomic import atomic_path

    im = Image.open(ch.image).convert("RGB")
    d = ImageDraw.Draw(im)
    r = max(3, round(max(im.size) / 120))
    found = result.marks_px
    for j, (x, y) in ch.joints.items():
        d.ellipse((x - r, y - r, x + r, y + r), outline=(0, 170, 0), width=2)
        if j in found:
            fx, fy = found[j]
            d.line((x, y, fx, fy), fill=(240, 200, 0), width=2)
    for j, (x, y) in found.items():
        colour = (
            (220, 30, 30) if j.startswith("Right") else (30, 60, 230) if j.startswith("Left") else (0, 0, 0)
        )
        d.ellipse((x - r, y - r, x + r, y + r), fill=colour)
    d.text((4, 4), f"{ch.name} ({result.kind}): PCK@0.2 {result.pck_20:.0%}", fill=(0, 0, 0))
    with atomic_path(path) as tmp:
        im.save(tmp, format="PNG")


def write_marks_report(
    characters: list[Character], results: list[CharacterResult], out: Path, command: str
) -> list[Path]:
    """report.md, results.json and overlays/<character>.png (annotation green, detected marks
    red for the right, blue for the left, black in the middle) into ``out``, as one set."""
    from ..atomic import atomic_folder, write_atomic, write_json_atomic

    with atomic_folder(out, lambda name: name in REPORT_NAMES) as scratch:
        (scratch / "overlays").mkdir()
        for ch, r in zip(characters, results, strict=True):
            _overlay(ch, r, scratch / "overlays" / f"{ch.name}.png")
        write_json_atomic(
            scratch / "results.json", {"command": command, "characters": [asdict(r) for r in results]}
        )
        write_atomic(
            scratch / "report.md",
            f"# Marks detected against annotated joints\n\n`{command}`\n\n"
            "PCK: the share of the 14 joints within 0.1 and 0.2 of the torso size (the mean of the "
            "annotation's two torso diagonals); a joint left out is a miss. L/R swaps: pairs of joints "
            "whose detections each lie nearer the other side's annotation. Reprojection: the default "
            "actor posed to the detected marks, its joints projected against the annotation. "
            "Matching: the stroke graph, the humanoid match and the marks, without the segmentation.\n\n"
            f"{_table(results)}\n\n## Error per joint (px, and over the torso size)\n\n"
            f"{_joints_table(results)}\n",
        )
    return [out / n for n in REPORT_NAMES]
