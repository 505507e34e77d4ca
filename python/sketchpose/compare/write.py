"""``compare.csv`` and ``compare.png``, written as one set."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .difference import JointDifference
from .pose import ComparedPose

COMPARE_NAMES = ("compare.csv", "compare.png")
CSV_COLUMNS = ("joint", "angle_deg", "world_angle_deg", "bone_deg")


def table_csv(rows: Sequence[JointDifference]) -> str:
    """The rows as CSV, in their order; a leaf's ``bone_deg`` is empty."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in rows:
        bone = "" if r.bone_deg is None else f"{r.bone_deg:.3f}"
        writer.writerow([r.joint, f"{r.angle_deg:.3f}", f"{r.world_angle_deg:.3f}", bone])
    return out.getvalue()


def _aligned(reference: ComparedPose, pose: ComparedPose) -> np.ndarray:
    """The reference's positions moved so that its root lies on the pose's: the two
    are drawn over each other, whatever their place in their worlds."""
    return reference.positions - reference.positions[0] + pose.positions[0]


def write_comparison(
    out: Path, pose: ComparedPose, reference: ComparedPose, rows: Sequence[JointDifference]
) -> list[Path]:
    """Writes ``compare.csv`` (``rows``) and ``compare.png`` (``pose`` solid, ``reference``
    dashed, in front, side and top views) into ``out`` as one set; returns their paths."""
    from ..atomic import atomic_folder, write_atomic
    from ..errors import InputError
    from ..render import views_png

    if out.exists() and not out.is_dir():
        raise InputError("output", f"{out} is a file, not a folder")
    at = {n: i for i, n in enumerate(reference.names)}
    order = [at[n] for n in pose.names]  # the reference in the pose's joint order
    with atomic_folder(out, lambda name: name in COMPARE_NAMES) as scratch:
        write_atomic(scratch / "compare.csv", table_csv(rows))
        views_png(
            scratch / "compare.png",
            positions=pose.positions,
            parents=pose.parents,
            names=pose.names,
            reference=_aligned(reference, pose)[order],
            title=f"{Path(pose.source).name} (solid) against {Path(reference.source).name} (dashed); "
            f"largest: {rows[0].joint} {rows[0].angle_deg:.0f} deg",
        )
    return [out / name for name in COMPARE_NAMES]
