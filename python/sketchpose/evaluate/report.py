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

from ..actors.prior import prior_clips
from ..atomic import atomic_folder, atomic_path, write_atomic
from .mocap import FLIP_MIN_DEG, VIA_MISS_PX, MocapRun, Sample
from .taylor import SIGN_RULE

__all__ = [
    "GOALS",
    "METHODS",
    "flips_table",
    "methods_table",
    "prior_split_table",
    "summary_table",
    "write_report",
]

GOALS = (
    ("torso+ends+via", 2.0, "pa_mpjpe_best_mm", 25.0, "best of the top k", "own"),
    ("torso+ends+via", 2.0, "pa_mpjpe_top1_mm", 40.0, "first solution", "own"),
    ("torso+ends", 2.0, "pa_mpjpe_best_mm", 60.0, "best of the top k", "own"),
    ("torso+ends+via", 2.0, "pa_mpjpe_best_mm", 45.0, "best of the top k", "default"),
)
"""The issue's goals: (marks, noise px, metric, mm, what, actor)."""

METHODS = (
    ("pa_mpjpe_top1_mm", "first", "ours, first"),
    ("pa_mpjpe_best_mm", "best", "ours, best of {k}"),
    ("taylor_oracle_mm", "taylor_oracle", "Taylor, true signs"),
    ("taylor_rule_mm", "taylor_rule", "Taylor, sign rule"),
)
"""(Sample field, per-joint key, label) of each method in the side-by-side tables."""

_ACTOR_NAMES = {"own": "own skeleton", "default": "default actor"}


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


def _of(run: MocapRun, actor: str) -> list[Sample]:
    return [s for s in run.samples if s.actor == actor]


def _suffix(actor: str) -> str:
    """Headings of the default actor's tables say so; the clip's own keep their old names."""
    return "" if actor == "own" else f" ({_ACTOR_NAMES[actor]})"


def summary_table(run: MocapRun, actor: str = "own") -> str:
    """Overall numbers per condition for one actor, as a Markdown table."""
    k = run.config.k
    lines = [
        f"| marks | noise (px) | frames | PA-MPJPE first (mm) mean / median | best of {k} (mm) mean / median "
        "| effector reprojection (px) | work (J) | time (ms) median / p95 | failed |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for marks, noise in _conditions(run):
        all_ = [s for s in _of(run, actor) if s.marks == marks and s.noise_px == noise]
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


def _per_clip(run: MocapRun, marks: str, noise: float, actor: str) -> str:
    k = run.config.k
    lines = [
        f"| clip | stature (m) | frames | first (mm) | best of {k} (mm) | reprojection (px) | work (J) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for clip in run.clips:
        ok = _ok(s for s in _of(run, actor) if s.clip == clip and s.marks == marks and s.noise_px == noise)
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
    for marks, noise, key, limit, what, actor in GOALS:
        who = "" if actor == "own" else f", {_ACTOR_NAMES[actor]}"
        goal = f"{marks}, {noise:g} px: {what} < {limit:g} mm{who}"
        ok = _ok(s for s in _of(run, actor) if s.marks == marks and s.noise_px == noise)
        if not ok:
            if actor in run.config.actors:
                lines.append(f"| {goal} | not run | |")
            continue
        value = _mean(ok, key)
        met = "yes" if value < limit else "no"
        lines.append(f"| {goal} | {value:.1f} mm | {met} |")
    return "\n".join(lines)


_PER_FRAME = [f.name for f in fields(Sample) if f.name != "joint_errors_mm"]


def _csv(run: MocapRun) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=_PER_FRAME, lineterminator="\n")
    writer.writeheader()
    for s in run.samples:
        row = asdict(s)
        del row["joint_errors_mm"]  # in joints.csv, averaged
        writer.writerow(row)
    return out.getvalue()


def _joint_means(run: MocapRun) -> dict[tuple[str, str, float, str, str], float]:
    """Mean error per (actor, marks, noise, method, joint role)."""
    sums: dict[tuple[str, str, float, str, str], list[float]] = defaultdict(list)
    for s in _ok(run.samples):
        for method, role, mm in s.joint_errors_mm:
            sums[(s.actor, s.marks, s.noise_px, method, role)].append(mm)
    return {key: float(np.mean(v)) for key, v in sums.items()}


def _joints_csv(run: MocapRun) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["actor", "marks", "noise_px", "method", "joint", "mean_error_mm"])
    for (actor, marks, noise, method, role), mm in _joint_means(run).items():
        writer.writerow([actor, marks, noise, method, role, f"{mm:.3f}"])
    return out.getvalue()


def _fmt(values: list[float]) -> str:
    """mean / median, or n/a where the method did not run (Taylor without via marks)."""
    kept = [v for v in values if not math.isnan(v)]
    if not kept:
        return "n/a"
    mean, median, _ = _stat(kept)
    return f"{mean:.1f} / {median:.1f}"


def _pct(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:.1f} %" if whole else "n/a"


def methods_table(run: MocapRun) -> str:
    """Ours (first, best of k) against Taylor (true signs, sign rule), each actor a column."""
    actors = run.config.actors
    head = " | ".join(f"{_ACTOR_NAMES[a]}: mm, mean / median" for a in actors)
    lines = [f"| marks | noise (px) | method | {head} |", "|---|---:|---|" + "---:|" * len(actors)]
    for marks, noise in _conditions(run):
        for key, _, label in METHODS:
            cells = [
                _fmt([getattr(s, key) for s in _ok(_of(run, a)) if s.marks == marks and s.noise_px == noise])
                for a in actors
            ]
            lines.append(f"| {marks} | {noise:g} | {label.format(k=run.config.k)} | {' | '.join(cells)} |")
    return "\n".join(lines)


def flips_table(run: MocapRun) -> str:
    """Depth flips of the limb segments and via marks left more than VIA_MISS_PX away."""
    k = run.config.k
    lines = [
        f"| marks | noise (px) | actor | limb segments | flipped: first | best of {k} | Taylor sign rule "
        f"| frames with a flip (first) | elbow marks > {VIA_MISS_PX:g} px "
        f"| knee marks > {VIA_MISS_PX:g} px |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for marks, noise in _conditions(run):
        for actor in run.config.actors:
            ok = _ok(s for s in _of(run, actor) if s.marks == marks and s.noise_px == noise)
            n = sum(s.segments for s in ok)
            taylor = _pct(sum(s.flips_taylor_rule for s in ok), n) if marks != "torso+ends" else "n/a"
            lines.append(
                f"| {marks} | {noise:g} | {_ACTOR_NAMES[actor]} | {n} "
                f"| {_pct(sum(s.flips_top1 for s in ok), n)} | {_pct(sum(s.flips_best for s in ok), n)} "
                f"| {taylor} | {_pct(sum(s.flips_top1 > 0 for s in ok), len(ok))} "
                f"| {_pct(sum(s.elbow_misses for s in ok), sum(s.elbow_marks for s in ok))} "
                f"| {_pct(sum(s.knee_misses for s in ok), sum(s.knee_marks for s in ok))} |"
            )
    return "\n".join(lines)


def _per_joint(run: MocapRun, marks: str, noise: float, means: dict) -> str:
    k = run.config.k
    columns = [(a, m, label) for a in run.config.actors for _, m, label in METHODS]
    many = len(run.config.actors) > 1
    names = [(f"{_ACTOR_NAMES[a]}: " if many else "") + label.format(k=k) for a, _, label in columns]
    roles = list(dict.fromkeys(r for (a, mk, n, _, r) in means if mk == marks and n == noise))
    lines = [f"| joint | {' | '.join(names)} |", "|---|" + "---:|" * len(columns)]
    for role in roles:
        cells = [means.get((a, marks, noise, m, role)) for a, m, _ in columns]
        lines.append(f"| {role} | {' | '.join('n/a' if c is None else f'{c:.1f}' for c in cells)} |")
    return "\n".join(lines)


def _per_clip_methods(run: MocapRun, marks: str, noise: float) -> str:
    k = run.config.k
    lines = [
        f"| clip | actor | frames | first (mm) | best of {k} (mm) | Taylor, true signs (mm) "
        "| Taylor, sign rule (mm) | flipped (first) | time per frame, median (ms) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for clip in run.clips:
        for actor in run.config.actors:
            ok = _ok(
                s for s in _of(run, actor) if s.clip == clip and s.marks == marks and s.noise_px == noise
            )
            if not ok:
                lines.append(f"| {clip} | {_ACTOR_NAMES[actor]} | 0 | | | | | | |")
                continue
            cells = [_fmt([getattr(s, key) for s in ok]).split(" / ")[0] for key, _, _ in METHODS]
            flips = _pct(sum(s.flips_top1 for s in ok), sum(s.segments for s in ok))
            t = float(np.median([s.time_ms for s in ok]))
            lines.append(
                f"| {clip} | {_ACTOR_NAMES[actor]} | {len(ok)} | {' | '.join(cells)} | {flips} | {t:.2f} |"
            )
    return "\n".join(lines)


def _plots(run: MocapRun, scratch: Path) -> None:
    k = run.config.k
    many = len(run.config.actors) > 1
    lines = [(a, m) for a in run.config.actors for m in run.config.marks]
    # the legend goes beside the axes once it would cover them
    fig = Figure(figsize=(10.4 if many else 6.4, 4.2), dpi=100)
    ax = fig.add_subplot()
    for colour, (actor, marks) in enumerate(lines):
        name = f"{_ACTOR_NAMES[actor]}, {marks}" if many else marks
        for key, style, what in (
            ("pa_mpjpe_top1_mm", "-o", "first"),
            ("pa_mpjpe_best_mm", "--s", f"best of {k}"),
            *([("taylor_oracle_mm", ":^", "Taylor, true signs")] if marks != "torso+ends" else []),
        ):
            noise = sorted(run.config.noise_px)
            ys = [
                np.mean(
                    [getattr(s, key) for s in _ok(_of(run, actor)) if s.marks == marks and s.noise_px == n]
                    or [np.nan]
                )
                for n in noise
            ]
            ax.plot(noise, ys, style, color=f"C{colour}", label=f"{name}: {what}")
    ax.set_xlabel("mark noise (px, per coordinate, 1000 px image)")
    ax.set_ylabel("PA-MPJPE (mm, mean)")
    ax.set_title(f"Error against noise ({len(run.clips)} clips, {run.config.camera})")
    ax.grid(alpha=0.3)
    if many:
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
        fig.subplots_adjust(left=0.07, right=0.62)
    else:
        ax.legend(fontsize=7)
    FigureCanvasAgg(fig)
    with atomic_path(scratch / "error_vs_noise.png") as tmp:
        fig.savefig(tmp, format="png")

    fig = Figure(figsize=(5.2, 5.0), dpi=100)
    ax = fig.add_subplot()
    ok = _ok(run.samples)
    top = max([s.pa_mpjpe_top1_mm for s in ok] or [1.0])
    for actor, marks in lines:
        pts = [(s.pa_mpjpe_top1_mm, s.pa_mpjpe_best_mm) for s in ok if s.marks == marks and s.actor == actor]
        if pts:
            a = np.array(pts)
            ax.scatter(
                a[:, 0], a[:, 1], s=8, alpha=0.5, label=f"{_ACTOR_NAMES[actor]}, {marks}" if many else marks
            )
    ax.plot([0, top], [0, top], color="grey", lw=0.8)
    ax.set_xlabel("PA-MPJPE of the first solution (mm)")
    ax.set_ylabel(f"PA-MPJPE of the best of the top {k} (mm)")
    ax.set_title("First solution against best of k, every frame")
    ax.legend(fontsize=8)
    FigureCanvasAgg(fig)
    with atomic_path(scratch / "top1_vs_best.png") as tmp:
        fig.savefig(tmp, format="png")


def prior_split_table(run: MocapRun) -> str:
    """First and best of k on the clips the pose prior was fitted on, and on the others."""
    fitted = prior_clips()
    k = run.config.k
    lines = [
        f"| marks | noise (px) | actor | clips | frames | first (mm) | best of {k} (mm) |",
        "|---|---:|---|---|---:|---:|---:|",
    ]
    for actor in run.config.actors:
        for marks, noise in _conditions(run):
            ok = _ok(s for s in _of(run, actor) if s.marks == marks and s.noise_px == noise)
            for label, part in (
                ("fitted on", [s for s in ok if s.clip in fitted]),
                ("held out", [s for s in ok if s.clip not in fitted]),
            ):
                top1, best = (
                    _stat([s.pa_mpjpe_top1_mm for s in part]),
                    _stat([s.pa_mpjpe_best_mm for s in part]),
                )
                lines.append(
                    f"| {marks} | {noise:g} | {_ACTOR_NAMES[actor]} | {label} | {len(part)} "
                    f"| {top1[0]:.1f} | {best[0]:.1f} |"
                )
    return "\n".join(lines)


_RIGID = ", the truth's torso held at rest (--rigid-torso)"


def _markdown(run: MocapRun, command: str) -> str:
    c = run.config
    actors = " and ".join(_ACTOR_NAMES[a] for a in c.actors)
    parts = [
        "# sketchpose: real-motion evaluation",
        "",
        f"Command: `{command}`",
        "",
        f"{len(run.clips)} clips, up to {c.frames} frames each, camera {c.camera}, seed {c.seed}, "
        f"top k = {c.k}, proportions {c.proportions}{_RIGID if c.rigid_torso else ''}. "
        "Each frame is seen from a random view (yaw uniform, pitch within +-15 deg, "
        "roll within +-5 deg) in a 1000 x 1000 image, the figure filling 80 % of it; the noise is "
        "Gaussian per coordinate. PA-MPJPE is over 17 joints (pelvis, spine, chest, neck, head, "
        "shoulders, elbows, wrists, hips, knees, ankles), in the clip's units as detected "
        "(the stature column). Reprojection: the first solution's end effectors against their marks.",
        "",
        f"Posed by: {actors}"
        + (" (scaled to each clip's stature, with its own bone lengths)." if "default" in c.actors else "."),
    ]
    for actor in c.actors:
        parts += ["", f"## Overall{_suffix(actor)}", "", summary_table(run, actor)]
    parts += [
        "",
        "## Against the goals",
        "",
        _goals(run),
        "",
        "For reference only (other data, learned models): VideoPose3D reaches 27.2 mm PA-MPJPE on "
        "Human3.6M from ground-truth 2D.",
        "",
        "## Methods side by side",
        "",
        "Taylor (2000), scaled orthographic, on the same frames and marks with the posing actor's "
        f"bone lengths: with the true depth signs, and with its sign rule ({SIGN_RULE}). Its scale "
        "(pixels per metre) is our first solution's orientation's, at the pelvis. It needs the elbows "
        "and knees marked (n/a without via marks); a spine joint between marks is put on the line "
        "between them where the rest pose has it.",
        "",
        methods_table(run),
        "",
        "## The pose prior's clips",
        "",
        'The pose prior (`docs/algorithms.md`, "Pose prior") was fitted on some of these clips '
        "(`pose_prior.json` names them); the others are held out.",
        "",
        prior_split_table(run),
        "",
        "## Depth flips and via marks",
        "",
        "A limb segment (upper arm, forearm, thigh, shin) is flipped when its depth direction, "
        "towards or away from the camera, is the opposite of the truth's; segments within "
        f"{FLIP_MIN_DEG:g} deg of the image plane in the truth are not counted. A via mark "
        f"(elbow, knee) is missed when the first solution leaves it more than {VIA_MISS_PX:g} px away.",
        "",
        flips_table(run),
    ]
    for actor in c.actors:
        for marks, noise in _conditions(run):
            parts += [
                "",
                f"## Per clip: {marks}, {noise:g} px{_suffix(actor)}",
                "",
                _per_clip(run, marks, noise, actor),
            ]
    for marks, noise in _conditions(run):
        parts += [
            "",
            f"## Per clip, methods and time: {marks}, {noise:g} px",
            "",
            _per_clip_methods(run, marks, noise),
        ]
    means = _joint_means(run)
    for marks, noise in _conditions(run):
        parts += [
            "",
            f"## Per joint (mm, mean): {marks}, {noise:g} px",
            "",
            _per_joint(run, marks, noise, means),
        ]
    if run.skipped:
        parts += ["", "## Skipped", ""] + [f"- {s.clip}: {s.reason}" for s in run.skipped]
    failed = [s for s in run.samples if s.error]
    if failed:
        reasons = defaultdict(int)
        for s in failed:
            reasons[s.error] += 1
        parts += ["", "## Frames that could not be posed", ""] + [f"- {n} x {r}" for r, n in reasons.items()]
    parts += [
        "",
        "Plots: `error_vs_noise.png`, `top1_vs_best.png`; every frame: `results.csv`; "
        "per joint: `joints.csv`.",
        "",
    ]
    return "\n".join(parts)


REPORT_NAMES = ("report.md", "results.csv", "joints.csv", "error_vs_noise.png", "top1_vs_best.png")


def write_report(run: MocapRun, out: Path, command: str) -> list[Path]:
    """Writes report.md, results.csv and the plots into ``out`` as one set: a reader of
    ``out`` sees the old report or the new one, whole (``atomic_folder``)."""
    with atomic_folder(out, lambda name: name in REPORT_NAMES) as scratch:
        write_atomic(scratch / "results.csv", _csv(run))
        write_atomic(scratch / "joints.csv", _joints_csv(run))
        write_atomic(scratch / "report.md", _markdown(run, command))
        _plots(run, scratch)
    return [out / n for n in REPORT_NAMES]
