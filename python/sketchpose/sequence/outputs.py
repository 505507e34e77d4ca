"""A posed sequence written out: of ``animation.bvh``, ``animation.glb``, ``result.jsonl``,
``report.md`` with its plots and, where imageio-ffmpeg is installed, ``overlay.mp4``
those asked for (``OUTPUTS``) and, from a video or a
folder of frames, the detected ``marks.jsonl``, as one set (``atomic_folder``: a reader
sees the old set or the new one, whole; files of an old set that the new one lacks go).

The BVH is in the rig's own hierarchy and channel layout when the actor came from a BVH
file (as ``rigs.export.export_bvh`` writes one frame), otherwise the default actor's
(centimetres, its zero pose the rest pose). ``result.jsonl`` holds one line per frame:
``{"frame", "interpolated", "swapped", "view", "limbs", "response"}``, ``response`` a
response v1 in the chosen view whose only solution is the final (smoothed) pose, scored as
the core scores the full-body solution of the chosen limb solutions; ``view`` and ``limbs``
(each target's limb solution, its rank) say which alternative was chosen, ``swapped``
whether the frame's left and right labels were swapped back (``swap.py``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import orjson
from scipy.spatial.transform import Rotation

from ..atomic import atomic_folder
from ..errors import InputError
from ..rigs.bvh import POSITION_CHANNELS, Bvh, format_bvh
from ..rigs.export import _BVH_CM, Posed, _default_tips, bvh_of_actor
from ..rigs.gltf import export_glb_clip
from .temporal import FloatArray, FrameResult, SequenceResult

__all__ = [
    "DEFAULT_OUTPUTS",
    "OUTPUTS",
    "OUTPUT_NAMES",
    "animation_bvh",
    "animation_glb",
    "frame_json",
    "parse_outputs",
    "report_md",
    "write_sequence",
]

PLOTS = ("residual.png", "alternatives.png", "angles.png")
OUTPUTS = {
    "bvh": ("animation.bvh",),
    "glb": ("animation.glb",),
    "jsonl": ("result.jsonl",),
    "report": ("report.md", *PLOTS),
    "overlay": ("overlay.mp4",),
}
"""What ``sketchpose video --outputs`` names, and the files each writes."""
DEFAULT_OUTPUTS = ("bvh", "glb", "jsonl", "report")
"""``write_sequence``'s default; ``sketchpose video`` adds the overlay from a video or a
folder of frames only: on a marks file's white canvas it costs more than the posing
(docs/performance.md)."""
OUTPUT_NAMES = (*(name for names in OUTPUTS.values() for name in names), "marks.jsonl")


def parse_outputs(text: str) -> tuple[str, ...]:
    """``--outputs``: comma-separated names of ``OUTPUTS``, or ``all``; ``InputError``
    naming ``--outputs`` for another."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if names == ["all"]:
        return tuple(OUTPUTS)
    for n in names:
        if n not in OUTPUTS:
            raise InputError(
                "--outputs",
                f"unknown output {n!r}; expected all or some of {', '.join(OUTPUTS)}, comma-separated",
            )
    if not names:
        raise InputError("--outputs", f"names no output; expected all or some of {', '.join(OUTPUTS)}")
    return tuple(n for n in OUTPUTS if n in names)


def _rig_tracks(seq: SequenceResult) -> tuple[Bvh, FloatArray, FloatArray]:
    """The BVH skeleton to write and, per frame and BVH joint, the translation (file
    units) and local rotation ``[x, y, z, w]``: ``export._rig_pose`` and
    ``export.actor_bvh_frame`` over all frames at once (a test ties them)."""
    actor = seq.actor
    local = np.array([f.local_rotations for f in seq.frames])
    root = np.array([f.positions[0] for f in seq.frames])
    frames = len(seq.frames)
    binding = actor.binding
    if binding is not None and binding.rig.kind == "bvh":
        rig = binding.rig
        bvh: Bvh = rig.source
        translations = np.tile(np.asarray(rig.offsets, dtype=np.float64), (frames, 1, 1))
        rotations = np.tile(np.asarray(rig.rest_rotations, dtype=np.float64), (frames, 1, 1))
        rotations[:, binding.joints] = local
        file_from_model = Rotation.from_quat(binding.model_from_file).inv()
        r0 = binding.joints[0]
        rotations[:, r0] = (file_from_model * Rotation.from_quat(local[:, 0])).as_quat()
        translations[:, r0] = file_from_model.apply(root) / binding.unit_m
        return bvh, translations, rotations
    bvh = bvh_of_actor(actor, _default_tips(actor))
    _, world_rest = actor.forward()
    rest = Rotation.from_quat(world_rest)
    rotations = np.empty_like(local)
    for i in range(len(actor)):
        p = actor.parents[i]
        turned = Rotation.from_quat(local[:, i]) * rest[i].inv()
        rotations[:, i] = (turned if p is None else rest[p] * turned).as_quat()
    translations = np.zeros((frames, len(actor), 3))
    translations[:, 0] = root / _BVH_CM
    return bvh, translations, rotations


def animation_bvh(seq: SequenceResult) -> str:
    """The animation as BVH text at the sequence's frame rate."""
    bvh, translations, rotations = _rig_tracks(seq)
    columns = []
    for i, j in enumerate(bvh.joints):
        order = j.rotation_order
        euler = np.zeros((len(seq.frames), 0))
        if order:
            with warnings.catch_warnings():  # at gimbal lock the angles still give the rotation
                warnings.simplefilter("ignore", UserWarning)
                euler = Rotation.from_quat(rotations[:, i]).as_euler(order, degrees=True)
        for c in j.channels:
            if c in POSITION_CHANNELS:
                columns.append(translations[:, i, "XYZ".index(c[0])])
            else:
                columns.append(euler[:, order.index(c[0])])
    motion = np.column_stack(columns) if columns else np.zeros((len(seq.frames), 0))
    return format_bvh(Bvh(bvh.joints, 1.0 / seq.options.fps, motion))


def animation_glb(seq: SequenceResult) -> bytes:
    """The animation as one GLB clip at the sequence's frame rate: on the rig's own file
    when it came from a GLB, else on capsule bones."""
    poses = [Posed(f.local_rotations, f.positions[0]) for f in seq.frames]
    return export_glb_clip(seq.actor, poses, seq.options.fps)


def frame_json(seq: SequenceResult, f: FrameResult) -> dict[str, Any]:
    """A frame's line of ``result.jsonl`` as JSON data."""
    body = f.result.to_json()
    local, world, positions = f.local_rotations.tolist(), f.world_rotations.tolist(), f.positions.tolist()
    joints = {
        n: {"local_rotation": local[i], "world_rotation": world[i], "position": positions[i]}
        for i, n in enumerate(seq.actor.names)
    }
    body["solutions"] = [{**f.scores, "limbs": f.limbs, "joints": joints}]
    return {
        "frame": f.frame,
        "interpolated": f.interpolated,
        "swapped": f.swapped,
        "view": f.view,
        "limbs": f.limbs,
        "response": body,
    }


def _choice(f: FrameResult) -> str:
    return ", ".join(f"{t} {k}" for t, k in f.limbs.items())


def _runs(seq: SequenceResult) -> list[tuple[int, int, int, str]]:
    """(first frame, last frame, view, limb solutions) of each run of one choice."""
    runs: list[tuple[int, int, int, str]] = []
    for f in seq.frames:
        key = (f.view, _choice(f))
        if runs and runs[-1][2:] == key:
            runs[-1] = (runs[-1][0], f.frame, *key)
        else:
            runs.append((f.frame, f.frame, *key))
    return runs


def report_md(seq: SequenceResult, source: str, seconds: float | None = None) -> str:
    """The report: settings, timings, the chosen alternative over time, per-frame residuals."""
    o, w = seq.options, seq.options.weights
    n = len(seq.frames)
    lines = [
        "# sketchpose video",
        "",
        f"- input: `{source}`, {n} frames at {o.fps:g} fps "
        f"({sum(f.interpolated for f in seq.frames)} interpolated, "
        f"{sum(f.swapped for f in seq.frames)} with left and right swapped back), actor `{seq.actor.name}`",
        f"- mode: {'temporal' if o.temporal else 'frame by frame'}, {o.views} view(s) per frame",
        f"- weights: fit {w.fit:g}/px, work {w.work:g}/J, rank {w.rank:g}, view {w.view:g}, "
        f"motion {w.motion:g}/cm (total cost {seq.cost:.1f})",
        f"- One-Euro (min cut-off Hz, beta, d cut-off Hz): marks {o.marks.min_cutoff:g}, {o.marks.beta:g}, "
        f"{o.marks.d_cutoff:g}; rotations {o.rotations.min_cutoff:g}, {o.rotations.beta:g}, "
        f"{o.rotations.d_cutoff:g}; root {o.root.min_cutoff:g}, {o.root.beta:g}, {o.root.d_cutoff:g}",
        "- time (s): " + ", ".join(f"{k} {v:.3f}" for k, v in seq.seconds.items()),
    ]
    if seconds is not None:
        lines.append(f"- end to end: {seconds:.2f} s, {n / seconds:.0f} frames/s")
    lines += [
        "",
        "## Chosen alternative over time",
        "",
        "Each limb's solution is its rank in the frame's view (1: least work among the best fits).",
        "",
        "| frames | view | limb solutions |",
        "|---|---|---|",
    ]
    lines += [f"| {a}-{b} | {v}{' (mirror)' if v else ''} | {c} |" for a, b, v, c in _runs(seq)]
    lines += [
        "",
        "## Plots",
        "",
        "![per-frame residual](residual.png)",
        "",
        "![chosen alternative over time](alternatives.png)",
        "",
        "![joint angles before and after smoothing](angles.png)",
        "",
        "## Per frame",
        "",
        "| frame | interpolated | view | orientation residual (px) | limb error (px) | work (J) |",
        "|---|---|---|---|---|---|",
    ]
    for f in seq.frames:
        lines.append(
            f"| {f.frame} | {'yes' if f.interpolated else ''} | {f.view} | "
            f"{f.result.orientation.residual_px:.2f} | {f.scores['error_px']:.2f} | "
            f"{f.scores['work_j']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def _plots(seq: SequenceResult, folder: Path) -> None:
    """``residual.png``, ``alternatives.png`` and ``angles.png`` (see ``report_md``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(len(seq.frames))
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(t, [f.result.orientation.residual_px for f in seq.frames], label="orientation residual")
    ax.plot(t, [f.scores["error_px"] for f in seq.frames], label="largest limb error")
    interp = [f.frame for f in seq.frames if f.interpolated]
    if interp:
        ax.plot(interp, np.zeros(len(interp)), "|", color="grey", label="interpolated frame")
    ax.set(xlabel="frame", ylabel="px", title="Per-frame residual")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "residual.png", dpi=90)
    plt.close(fig)

    targets = list(dict.fromkeys(k for f in seq.frames for k in f.limbs))
    fig, ax = plt.subplots(figsize=(8, 0.4 * (len(targets) + 1) + 1.2))
    ax.step(t, [f.view for f in seq.frames], where="mid", label="view (1: mirror)")
    for k, target in enumerate(targets, start=1):
        ranks = [f.limbs.get(target, 0) for f in seq.frames]
        ax.step(t, [2 * k + (r - 1) / 4 for r in ranks], where="mid", label=target)
    ax.set_yticks([0, *(2 * k for k in range(1, len(targets) + 1))], ["view", *targets])
    ax.set(xlabel="frame", title="Chosen alternative (each limb: its solution's rank, a quarter step each)")
    fig.tight_layout()
    fig.savefig(folder / "alternatives.png", dpi=90)
    plt.close(fig)

    raw = seq.raw_local_rotations
    smooth = np.array([f.local_rotations for f in seq.frames])
    moving = np.argsort(
        -np.ptp(Rotation.from_quat(raw.reshape(-1, 4)).magnitude().reshape(raw.shape[:2]), axis=0)
    )
    joints = [int(j) for j in moving[:4]]
    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 1.8 * len(joints) + 0.5), sharex=True, squeeze=False)
    for ax, j in zip(axes[:, 0], joints, strict=True):
        ax.plot(t, np.degrees(Rotation.from_quat(raw[:, j]).magnitude()), color="#bbbbbb", label="before")
        ax.plot(t, np.degrees(Rotation.from_quat(smooth[:, j]).magnitude()), label="after smoothing")
        ax.set_ylabel(f"{seq.actor.names[j]} (deg)", fontsize=8)
    axes[0, 0].set_title("Joint angles (rotation from the parent), the four that move most")
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("frame")
    fig.tight_layout()
    fig.savefig(folder / "angles.png", dpi=90)
    plt.close(fig)


def _bones(actor_parents: list[int | None]) -> list[tuple[int, int]]:
    return [(p, i) for i, p in enumerate(actor_parents) if p is not None]


Backgrounds = Callable[[], Iterable[npt.NDArray[np.uint8]]]
"""The frames the sequence was detected in, decoded afresh (``(h, w, 3)`` RGB each)."""


def _overlay(seq: SequenceResult, path: Path, backgrounds: Backgrounds | None = None) -> None:
    """``overlay.mp4``: each frame's marks (dots) and the posed skeleton projected through
    the frame's view, on the frame itself where ``backgrounds`` gives them, else on a
    white canvas the size of the image (at most 640 px wide)."""
    import imageio_ffmpeg
    from PIL import Image, ImageDraw

    header = seq.frames[0].request.image
    k = min(1.0, 640.0 / header.width)
    size = (max(16, int(header.width * k) // 16 * 16), max(16, int(header.height * k) // 16 * 16))
    sx, sy = size[0] / header.width, size[1] / header.height
    bones = _bones(seq.actor.parents)
    writer = imageio_ffmpeg.write_frames(str(path), size, fps=seq.options.fps, macro_block_size=16)
    writer.send(None)
    pictures = iter(backgrounds()) if backgrounds is not None else None
    try:
        for f in seq.frames:
            picture = next(pictures, None) if pictures is not None else None
            if picture is None:
                img = Image.new("RGB", size, "white")
            else:
                img = Image.fromarray(picture).resize(size, Image.Resampling.BILINEAR)
            draw = ImageDraw.Draw(img)
            px = f.result.orientation.project(f.positions) * (sx, sy)
            for a, b in bones:
                draw.line([tuple(px[a]), tuple(px[b])], fill=(40, 90, 200), width=3)
            colour = (160, 160, 160) if f.interpolated else (220, 60, 40)
            for key, (x, y) in zip(seq.mark_keys, seq.marks[f.frame] * (sx, sy), strict=True):
                if math.isnan(x):
                    continue
                r = 3 if key[0] == "orient" else 4  # torso marks square, limb marks round
                shape = draw.rectangle if key[0] == "orient" else draw.ellipse
                shape((x - r, y - r, x + r, y + r), outline=colour, width=2)
            label = f"frame {f.frame}{' (interpolated)' if f.interpolated else ''}"
            draw.text((6, 6), label, fill=(0, 0, 0), stroke_width=2, stroke_fill=(255, 255, 255))
            writer.send(np.asarray(img, dtype=np.uint8).tobytes())
    finally:
        writer.close()
        if pictures is not None and hasattr(pictures, "close"):
            pictures.close()  # a video's decoder stops with its generator


def _owns(name: str) -> bool:
    return name in OUTPUT_NAMES


def write_sequence(
    seq: SequenceResult,
    out: Path,
    source: str,
    seconds: float | None = None,
    *,
    outputs: tuple[str, ...] = DEFAULT_OUTPUTS,
    marks: bytes | None = None,
    backgrounds: Backgrounds | None = None,
) -> tuple[list[Path], list[str]]:
    """Writes the set of ``outputs`` (names of ``OUTPUTS``) into ``out`` in one step;
    returns the paths and notes (what was not written, and why). ``marks`` is written as
    ``marks.jsonl`` (the marks the sequence was posed from); ``backgrounds`` are the
    frames the overlay draws on."""
    if out.exists() and not out.is_dir():
        raise InputError("output", f"{out} is a file, not a folder")
    for name in OUTPUT_NAMES:  # never swap away, nor over, a folder that the user made
        if (out / name).is_dir() and not (out / name).is_symlink():
            raise InputError("output", f"{out / name} is a folder, not a file; remove it or choose another")
    notes: list[str] = []
    if "overlay" in outputs:
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            notes.append("overlay.mp4 not written: it needs imageio-ffmpeg (pip install 'sketchpose[video]')")
            outputs = tuple(o for o in outputs if o != "overlay")
    names = [name for o in outputs for name in OUTPUTS[o]]
    if marks is not None:
        names.append("marks.jsonl")
    with atomic_folder(out, _owns) as scratch:
        if "bvh" in outputs:
            (scratch / "animation.bvh").write_text(animation_bvh(seq), encoding="utf-8")
        if "glb" in outputs:
            (scratch / "animation.glb").write_bytes(animation_glb(seq))
        if "jsonl" in outputs:
            with open(scratch / "result.jsonl", "wb") as fh:
                for f in seq.frames:
                    fh.write(orjson.dumps(frame_json(seq, f)) + b"\n")
        if "report" in outputs:
            (scratch / "report.md").write_text(report_md(seq, source, seconds), encoding="utf-8")
            _plots(seq, scratch)
        if marks is not None:
            (scratch / "marks.jsonl").write_bytes(marks)
        if "overlay" in outputs:
            _overlay(seq, scratch / "overlay.mp4", backgrounds)
    return [out / name for name in names], notes
