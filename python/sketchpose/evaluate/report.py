"""The mocap evaluation's outputs: ``results.csv``, ``report.md`` and two plots."""

from __future__ import annotations

import csv
import io
import math
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..atomic import atomic_folder, atomic_path, write_atomic
from .mocap import MocapRun, Sample

__all__ = ["GOALS", "summary_table", "write_report"]

GOALS = (
    ("torso+ends+via", 2.0, "pa_mpjpe_best_mm", 25.0, "best of the top k"),
    ("torso+ends+via", 2.0, "pa_mpjpe_top1_mm", 40.0, "first solution"),
    ("torso+ends", 2.0, "pa_mpjpe_best_mm", 60.0, "best of the top k"),
)
"""The issue's goals: (marks, noise px, metric, mm, what)."""


def _ok(samples: Iterable[Sample]) -> list[Sample]:
    return [s for s in samples if not s.error]


def _stat(values: list[float]) -> tuple[float, float, float]:
    """mean, median, p95 (NaN when empty)."""
    if not values:
        return math.nan, math.nan, math.nan
    a = np.asarray(values)
    return float(a.mean()), float(np.median(a)), float(np.percentile(a, 95))


def _conditions(run: MocapRun) -> list[tuple[str, float]]:
    return [(m, n) for m in run.config.marks for n in run.config.noise_px]


def summary_table(run: MocapRun) -> str:
    """Overall numbers per condition, as a Markdown table."""
    k = run.config.k
    lines = [
        f"| marks | noise (px) | frames | PA-MPJPE first (mm) mean / median | best of {k} (mm) mean / median "
        "| effector reprojection (px) | work (J) | time (ms) median / p95 | failed |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for marks, noise in _conditions(run):
        all_ = [s for s in run.samples if s.marks == marks and s.noise_px == noise]
        ok = _ok(all_)
        top1, best = _stat([s.pa_mpjpe_top1_mm for s in ok]), _stat([s.pa_mpjpe_best_mm for s in ok])
        reproj, work = _stat([s.reprojection_px for s in ok]), _stat([s.work_j for s in ok])
        t = _stat([s.time_ms for s in ok])
        lines.append(
            f"| {marks} | {noise:g} | {len(ok)} | {top1[0]:.1f} / {top1[1]:.1f} "
            f"| {best[0]:.1f} / {best[1]:.1f} | {reproj[0]:.2f} | {work[0]:.1f} "
            f"| {t[1]:.2f} / {t[2]:.2f} | {len(all_) - len(ok)} |"
        )
    return "\n".join(lines)


def _mean(samples: list[Sample], key: str) -> float:
    return float(np.mean([getattr(s, key) for s in samples]))


def _per_clip(run: MocapRun, marks: str, noise: float) -> str:
    k = run.config.k
    lines = [
        f"| clip | stature (m) | frames | first (mm) | best of {k} (mm) | reprojection (px) | work (J) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for clip in run.clips:
        ok = _ok(s for s in run.samples if s.clip == clip and s.marks == marks and s.noise_px == noise)
        if not ok:
            lines.append(f"| {clip} | | 0 | | | | |")
            continue
        lines.append(
            f"| {clip} | {ok[0].stature_m:.2f} | {len(ok)} | {_mean(ok, 'pa_mpjpe_top1_mm'):.1f} "
            f"| {_mean(ok, 'pa_mpjpe_best_mm'):.1f} | {_mean(ok, 'reprojection_px'):.2f} "
            f"| {_mean(ok, 'work_j'):.1f} |"
        )
    return "\n".join(lines)


def _goals(run: MocapRun) -> str:
    lines = ["| goal | measured (mean) | met |", "|---|---:|---|"]
    for marks, noise, key, limit, what in GOALS:
        ok = _ok(s for s in run.samples if s.marks == marks and s.noise_px == noise)
        if not ok:
            lines.append(f"| {marks}, {noise:g} px: {what} < {limit:g} mm | not run | |")
            continue
        value = _mean(ok, key)
        met = "yes" if value < limit else "no"
        lines.append(f"| {marks}, {noise:g} px: {what} < {limit:g} mm | {value:.1f} mm | {met} |")
    return "\n".join(lines)


def _csv(run: MocapRun) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=[f.name for f in fields(Sample)], lineterminator="\n")
    writer.writeheader()
    for s in run.samples:
        writer.writerow(asdict(s))
    return out.getvalue()


def _plots(run: MocapRun, scratch: Path) -> None:
    k = run.config.k
    fig = Figure(figsize=(6.4, 4.2), dpi=100)
    ax = fig.add_subplot()
    for colour, marks in enumerate(run.config.marks):
        for key, style, what in (
            ("pa_mpjpe_top1_mm", "-o", "first"),
            ("pa_mpjpe_best_mm", "--s", f"best of {k}"),
        ):
            noise = sorted(run.config.noise_px)
            ys = [
                np.mean(
                    [getattr(s, key) for s in _ok(run.samples) if s.marks == marks and s.noise_px == n]
                    or [np.nan]
                )
                for n in noise
            ]
            ax.plot(noise, ys, style, color=f"C{colour}", label=f"{marks}: {what}")
    ax.set_xlabel("mark noise (px, per coordinate, 1000 px image)")
    ax.set_ylabel("PA-MPJPE (mm, mean)")
    ax.set_title(f"Error against noise ({len(run.clips)} clips, {run.config.camera})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    FigureCanvasAgg(fig)
    with atomic_path(scratch / "error_vs_noise.png") as tmp:
        fig.savefig(tmp, format="png")

    fig = Figure(figsize=(5.2, 5.0), dpi=100)
    ax = fig.add_subplot()
    ok = _ok(run.samples)
    top = max([s.pa_mpjpe_top1_mm for s in ok] or [1.0])
    for marks in run.config.marks:
        pts = [(s.pa_mpjpe_top1_mm, s.pa_mpjpe_best_mm) for s in ok if s.marks == marks]
        if pts:
            a = np.array(pts)
            ax.scatter(a[:, 0], a[:, 1], s=8, alpha=0.5, label=marks)
    ax.plot([0, top], [0, top], color="grey", lw=0.8)
    ax.set_xlabel("PA-MPJPE of the first solution (mm)")
    ax.set_ylabel(f"PA-MPJPE of the best of the top {k} (mm)")
    ax.set_title("First solution against best of k, every frame")
    ax.legend(fontsize=8)
    FigureCanvasAgg(fig)
    with atomic_path(scratch / "top1_vs_best.png") as tmp:
        fig.savefig(tmp, format="png")


_RIGID = ", the truth's torso held at rest (--rigid-torso)"


def _markdown(run: MocapRun, command: str) -> str:
    c = run.config
    parts = [
        "# sketchpose: real-motion evaluation",
        "",
        f"Command: `{command}`",
        "",
        f"{len(run.clips)} clips, up to {c.frames} frames each, camera {c.camera}, seed {c.seed}, "
        f"top k = {c.k}{_RIGID if c.rigid_torso else ''}. "
        "Each frame is seen from a random view (yaw uniform, pitch within +-15 deg, "
        "roll within +-5 deg) in a 1000 x 1000 image, the figure filling 80 % of it; the noise is "
        "Gaussian per coordinate. PA-MPJPE is over 17 joints (pelvis, spine, chest, neck, head, "
        "shoulders, elbows, wrists, hips, knees, ankles), in the clip's units as detected "
        "(the stature column). Reprojection: the first solution's end effectors against their marks.",
        "",
        "## Overall",
        "",
        summary_table(run),
        "",
        "## Against the goals",
        "",
        _goals(run),
        "",
        "For reference only (other data, learned models): VideoPose3D reaches 27.2 mm PA-MPJPE on "
        "Human3.6M from ground-truth 2D.",
    ]
    for marks, noise in _conditions(run):
        parts += ["", f"## Per clip: {marks}, {noise:g} px", "", _per_clip(run, marks, noise)]
    if run.skipped:
        parts += ["", "## Skipped", ""] + [f"- {s.clip}: {s.reason}" for s in run.skipped]
    failed = [s for s in run.samples if s.error]
    if failed:
        reasons = defaultdict(int)
        for s in failed:
            reasons[s.error] += 1
        parts += ["", "## Frames that could not be posed", ""] + [f"- {n} x {r}" for r, n in reasons.items()]
    parts += ["", "Plots: `error_vs_noise.png`, `top1_vs_best.png`; every frame: `results.csv`.", ""]
    return "\n".join(parts)


REPORT_NAMES = ("report.md", "results.csv", "error_vs_noise.png", "top1_vs_best.png")


def write_report(run: MocapRun, out: Path, command: str) -> list[Path]:
    """Writes report.md, results.csv and the plots into ``out`` as one set: a reader of
    ``out`` sees the old report or the new one, whole (``atomic_folder``)."""
    with atomic_folder(out, lambda name: name in REPORT_NAMES) as scratch:
        write_atomic(scratch / "results.csv", _csv(run))
        write_atomic(scratch / "report.md", _markdown(run, command))
        _plots(run, scratch)
    return [out / n for n in REPORT_NAMES]
