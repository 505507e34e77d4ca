"""The ``sketchpose`` command line.

Exit codes: 0 success, 2 bad input or usage (one line on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import os
import sys
import tempfile
import traceback
import warnings
from collections.abc import Iterator, Sequence
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from .errors import InputError

# Each command imports what it uses inside its function: building the parser loads no
# NumPy, SciPy, pydantic or Matplotlib, so --version, --help and usage errors are quick
# and `pose` pays only for what posing needs.
if TYPE_CHECKING:
    from .actor import Actor
    from .request import PoseRequest
    from .result import PoseResult
    from .sequence import MarkedFrames
    from .sequence.frames import Frames


class _Names(Sequence[str]):
    """A tuple of names that a heavy module defines (argparse choices, say), imported
    only when argparse reads it: when an option is parsed or the help is printed."""

    def __init__(self, module: str, attribute: str) -> None:
        self._module, self._attribute = module, attribute

    @cached_property
    def _names(self) -> tuple[str, ...]:
        return tuple(getattr(importlib.import_module(self._module, __package__), self._attribute))

    def __getitem__(self, index: Any) -> Any:
        return self._names[index]

    def __len__(self) -> int:
        return len(self._names)


FORMATS = _Names(".rigs.export", "FORMATS")
UNITS = _Names(".rigs", "UNITS")
MARK_SETS = _Names(".evaluate", "MARK_SETS")
CAMERAS = _Names(".evaluate.mocap", "CAMERAS")
ACTORS = _Names(".evaluate.mocap", "ACTORS")


class _Version(argparse.Action):
    """``--version``: the native module's version, read only when asked (loading the
    extension takes about 3 ms and no NumPy; importlib.metadata takes about 100 ms)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> NoReturn:
        from ._native import __version__

        print(f"sketchpose {__version__}")
        parser.exit()


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors on one line with exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _fail(message: str) -> NoReturn:
    print(f"sketchpose: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _internal_error(e: Exception) -> NoReturn:
    """Exit 1 with one line naming the defect; the traceback goes to a log file."""
    with tempfile.NamedTemporaryFile("w", prefix="sketchpose-error-", suffix=".log", delete=False) as log:
        traceback.print_exception(e, file=log)
    print(
        f"sketchpose: internal error: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
        f" (a bug in sketchpose, not in your input; traceback in {log.name})",
        file=sys.stderr,
    )
    sys.exit(1)


def _table(result: PoseResult) -> str:
    o = result.orientation
    lines = [
        f"orientation: residual {o.residual_px:.2f} px over {len(o.residuals_px)} marks "
        f"({len(result.alternatives)} alternative{'s' if len(result.alternatives) != 1 else ''})",
        f"{'rank':>4}  {'work (J)':>9}  {'score (J)':>9}  {'error (px)':>10}  {'iterations':>10}  "
        f"{'time (us)':>9}  converged",
    ]
    for s in result.solutions:
        lines.append(
            f"{s.rank:>4}  {s.work_j:>9.2f}  {s.plausibility.score_j:>9.2f}  {s.error_px:>10.2f}  "
            f"{s.iterations:>10d}  {s.time_us:>9.1f}  {'yes' if s.converged else 'no'}"
        )
    return "\n".join(lines)


_SET_HELP = (
    "Its files are replaced in one step, so a reader sees the old set or the new one, whole, "
    "even when the run is killed; in a folder that holds other files too, they are switched "
    "one by one (README: Outputs)"
)


def _run(
    req: PoseRequest,
    base: Path,
    out: Path,
    actor: Actor | None = None,
    formats: Sequence[str] = (),
    image_outside_ok: bool = False,
) -> None:
    from .outputs import pose_into

    result, written = pose_into(req, base, out, actor, formats, image_outside_ok)
    print(_table(result))
    print(f"wrote {', '.join(str(p) for p in written)}")


def _cmd_demo(args: argparse.Namespace) -> None:
    from .actor import Actor
    from .demo import DEMO_DIR, demo_request

    req = demo_request()
    print(f"demo: AnimatedDrawings char4 (MIT), the default actor ({args.stature:.2f} m, {args.mass:.0f} kg)")
    _run(req, DEMO_DIR, Path(args.output), Actor.default(args.stature, args.mass), args.format)


def _cmd_pose(args: argparse.Namespace) -> None:
    from .outputs import actor_for, read_request

    path = Path(args.request)
    req = read_request(path)
    _run(
        req,
        path.parent,
        Path(args.output),
        actor_for(req, path.parent, unit=args.unit, roles=args.roles),
        formats=args.format,
        image_outside_ok=args.allow_image_outside,
    )


def _cmd_actor(args: argparse.Namespace) -> None:
    from .actor import Actor

    actor = Actor.load(args.name, unit=args.unit, roles=args.roles)
    if args.json:
        print(json.dumps(actor.to_json(), indent=2, allow_nan=False))
        return
    positions = actor.rest_positions()
    print(f"{actor!r}")
    if actor.binding is not None:
        b = actor.binding
        print(
            f"rig: {b.rig.kind}, {len(b.rig)} joints ({len(actor)} in the actor), unit {b.unit} "
            f"(stature {b.stature_m:.2f} m), rest pose: {b.rig.extra.get('rest', 'the nodes as stored')}, "
            f"{len(b.roles)} roles"
        )
    print(f"{'joint':<14} {'parent':<14} {'rest position (m)':>26} {'mass (kg)':>9}  limit")
    for i, j in enumerate(actor.joints):
        parent = "-" if j["parent"] is None else actor.names[j["parent"]]
        pos = " ".join(f"{v:7.3f}" for v in positions[i])
        print(f"{j['name']:<14} {parent:<14} {pos:>26} {j['mass_kg']:>9.2f}  {j['limit']['type']}")


def _cmd_bench(args: argparse.Namespace) -> None:
    from . import bench

    out = Path(args.output)
    if args.bench == "paper":
        bench.run_paper(out, experiments=args.experiments, seed=args.seed)
    elif args.bench == "scaling":
        bench.run_scaling(out, trials=args.trials, seed=args.seed)
    else:
        bench.run_peers(out, experiments=args.experiments, seed=args.seed)


def _add_bench(sub: Any) -> None:
    b = sub.add_parser(
        "bench",
        help="reproduce the paper's experiments against the baselines",
        description="Benchmarks (docs/performance.md): 'paper' runs the paper's experiments for every "
        "method, 'scaling' times chains of 2 to 30 joints, 'peers' compares with IK libraries "
        "(the optional 'bench' extra: ikpy, pybullet; Blender: pip install bpy).",
    )
    kinds = b.add_subparsers(dest="bench", required=True, parser_class=_Parser)
    paper = kinds.add_parser(
        "paper",
        help="the paper's experiments: report.md, table1.csv, figures, summary.json",
        description="About 250 experiments as in the paper's section 5, for every method; writes "
        "report.md, table1.csv, fig7_error_vs_time.png, work_by_method.png, convergence.png and "
        "summary.json into the output folder.",
    )
    paper.add_argument("--experiments", type=int, default=250, help="number of experiments (default: 250)")
    scaling = kinds.add_parser(
        "scaling",
        help="time per solve against chain length (2 to 30 joints)",
        description="Synthetic chains of 2 to 30 joints; writes scaling.md, scaling.png and scaling.json.",
    )
    scaling.add_argument("--trials", type=int, default=20, help="targets per chain length (default: 20)")
    peers = kinds.add_parser(
        "peers",
        help="the arm tasks through ikpy, pybullet and Blender, beside ours",
        description="The paper's arm experiments through peer IK libraries (given the ray's closest "
        "point as their target) beside sketchpose's methods; writes peers.md and peers.json. Needs the "
        "optional 'bench' extra (pip install 'sketchpose[bench]'); Blender's IK needs bpy, installed "
        "apart (pip install bpy: about 1 GB, Python 3.11 only); missing libraries are skipped.",
    )
    peers.add_argument("--experiments", type=int, default=100, help="number of arm tasks (default: 100)")
    for p, default in (
        (paper, "out/bench/paper"),
        (scaling, "out/bench/scaling"),
        (peers, "out/bench/peers"),
    ):
        p.add_argument(
            "--seed",
            type=int,
            default=0,
            help="random seed (default: 0); the same seed gives the same numbers",
        )
        p.add_argument("-o", "--output", default=default, help="output folder (default: %(default)s)")
        p.set_defaults(run=_cmd_bench)


def _formats(text: str) -> list[str]:
    formats = [f.strip().lower() for f in text.split(",") if f.strip()]
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise argparse.ArgumentTypeError(
            f"unknown format '{','.join(unknown)}'; expected a list of {', '.join(FORMATS)}"
        )
    return list(dict.fromkeys(formats))


def _format_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--format",
        type=_formats,
        default=[],
        metavar="bvh,glb,json",
        help="also write the best solution as pose.bvh, pose.glb and/or pose.json (default: none)",
    )


def _rig_options(p: argparse.ArgumentParser, list_units: bool = True) -> None:
    # Help that lists the units imports the rig readers (and SciPy), as argparse reads the
    # choices of any option whose help it formats: a command whose help must be quick
    # (pose) leaves the check to the rig reader, which names the units.
    p.add_argument(
        "--unit",
        choices=UNITS if list_units else None,
        metavar="UNIT",  # with a metavar, add_argument does not read the choices yet
        default=None,
        help="a rig file's length unit: "
        + ("%(choices)s" if list_units else "m, cm, ... as sketchpose actor --help lists")
        + " (default: detected)",
    )
    p.add_argument(
        "--roles", default=None, metavar="MAPPING.json", help="joint name -> role overrides for a rig file"
    )


def _cmd_convert(args: argparse.Namespace) -> None:
    from .actor import Actor
    from .rigs import frame_placement
    from .rigs.export import Posed, write_pose

    out = Path(args.output)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        _fail(f"output: unsupported file type '{out.suffix or out.name}'; expected .bvh, .glb or .json")
    actor = (
        Actor.load(Path(args.input), unit=args.unit, roles=args.roles)
        if args.input != "default"
        else Actor.default()
    )
    posed = Posed.rest(actor)
    if args.frame is not None:
        if actor.binding is None or actor.binding.rig.kind != "bvh":
            _fail("--frame: only a BVH clip has frames")
        bvh = actor.binding.rig.source
        if not 0 <= args.frame < len(bvh.motion):
            _fail(f"--frame: {args.frame} is outside the clip's {len(bvh.motion)} frames")
        local, shift = frame_placement(actor.binding, *bvh.frame(args.frame))
        positions, _ = actor.forward(local, None, shift)
        posed = Posed(local, positions[0])
    if not out.parent.is_dir():
        _fail(f"output: the folder {out.parent} does not exist")
    write_pose(actor, posed, out, fmt)
    print(f"{actor!r} -> {out}")


def _cmd_compare(args: argparse.Namespace) -> None:
    import hashlib

    from .actor import Actor
    from .compare import differences, read_pose, write_comparison

    actor, sha = Actor.default(), None
    if args.actor != "default":
        rig = Path(args.actor)
        actor = Actor.load(rig, unit=args.unit, roles=args.roles)
        sha = hashlib.sha256(rig.read_bytes()).hexdigest()  # a session names its rig by it
    pose = read_pose(args.pose, actor, sha)
    reference = read_pose(args.reference, actor, sha)
    rows = differences(pose, reference)
    written = write_comparison(Path(args.output), pose, reference, rows)
    for r in rows[: args.top]:
        bone = "" if r.bone_deg is None else f", bone {r.bone_deg:6.1f} deg"
        print(f"{r.joint:<16} {r.angle_deg:6.1f} deg{bone}")
    print(f"wrote {', '.join(str(p) for p in written)}")


def _list_of(kind: type, allowed: Sequence[str] | None = None) -> Any:
    def parse(text: str) -> list[Any]:
        items = [t.strip() for t in text.split(",") if t.strip()]
        try:
            values = [kind(t) for t in items]
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of numbers") from None
        bad = [
            v for v in values if (allowed is not None and v not in allowed) or (kind is float and not v >= 0)
        ]
        if bad or not values:
            expected = f"one or more of {', '.join(allowed)}" if allowed else "numbers >= 0"
            raise argparse.ArgumentTypeError(f"'{text}': expected {expected}, comma-separated")
        return list(dict.fromkeys(values))

    return parse


def _cmd_eval_mocap(args: argparse.Namespace) -> None:
    from .evaluate import MocapConfig, run_mocap
    from .evaluate.report import methods_table, summary_table, write_report

    clips: list[Path] = []
    for item in args.clips:
        path = Path(item)
        clips.extend(sorted(path.rglob("*.bvh")) if path.is_dir() else [path])
    if not clips:
        _fail("clips: no .bvh files given or found (is the data folder there?)")
    if args.sequence:
        _eval_sequence(args, clips)
        return
    args.frames = 20 if args.frames is None else args.frames
    if args.frames < 1:
        _fail(f"--frames: must be >= 1, got {args.frames}")
    if not 1 <= args.k <= 32:
        _fail(f"-k: must be between 1 and 32, got {args.k}")
    config = MocapConfig(
        frames=args.frames,
        noise_px=tuple(args.noise_px),
        marks=tuple(args.marks),
        camera=args.camera,
        seed=args.seed,
        k=args.k,
        rigid_torso=args.rigid_torso,
        actors=tuple(args.actor),
        proportions=args.proportions,
    )
    run = run_mocap(clips, config, progress=lambda line: print(line, file=sys.stderr, flush=True))
    if not run.clips:
        _fail("clips: none of the clips could be evaluated (see the messages above)")
    command = "sketchpose eval mocap " + " ".join(sys.argv[3:] if len(sys.argv) > 3 else [])
    written = write_report(run, Path(args.output), command.strip())
    for actor in config.actors:
        if len(config.actors) > 1:
            print(f"{actor}:")
        print(summary_table(run, actor))
    print(methods_table(run))
    print(f"wrote {', '.join(str(p) for p in written)}")


def _cmd_eval_marks(args: argparse.Namespace) -> None:
    from .evaluate.drawings import characters
    from .evaluate.marks import evaluate_marks, write_marks_report

    chars = characters(Path(args.dataset))
    results = evaluate_marks(chars, args.kind, progress=lambda line: print(line, file=sys.stderr, flush=True))
    command = "sketchpose eval marks " + " ".join(sys.argv[3:] if len(sys.argv) > 3 else [])
    written = write_marks_report(chars, results, Path(args.output), command.strip())
    for r in results:
        line = r.error or f"PCK@0.1 {r.pck_10:.0%}, PCK@0.2 {r.pck_20:.0%}, swaps {r.swaps}/{r.pairs}"
        print(f"{r.name}: {line}")
    print(f"wrote {', '.join(str(p) for p in written)}")


def _eval_sequence(args: argparse.Namespace, clips: list[Path]) -> None:
    from .atomic import atomic_folder
    from .evaluate.sequence import TUNING_CLIPS, overall, run_sequences, sequence_table

    frames = 300 if args.frames is None else args.frames
    if frames < 3:
        _fail(f"--frames: a sequence needs >= 3 frames, got {frames}")
    if len(args.noise_px) != 1:
        _fail("--noise-px: --sequence takes one noise level")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        _fail(f"output: {out} is a file, not a folder")
    from .sequence import SequenceOptions

    feet = _foot_contact(args)
    rows = run_sequences(
        clips,
        frames,
        args.noise_px[0],
        args.seed,
        SequenceOptions(depth_band_deg=args.depth_band_deg, foot_contact=feet),
        progress=lambda line: print(line, file=sys.stderr, flush=True),
    )
    if not rows:
        _fail("clips: none of the clips could be evaluated (see the messages above)")
    table = sequence_table(rows)
    held = [r for r in rows if r.clip not in TUNING_CLIPS] or rows
    each, temporal = overall(held, "per-frame"), overall(held, "temporal")
    checks = [
        ("temporal PA-MPJPE <= per-frame", temporal.pa_mpjpe_mm <= each.pa_mpjpe_mm),
        ("temporal accel error <= 1/3 of per-frame", temporal.accel_error_mm <= each.accel_error_mm / 3),
        ("temporal flip rate < 1 %", temporal.flip_rate < 0.01),
    ]
    command = "sketchpose eval mocap " + " ".join(sys.argv[3:])
    report = "\n".join(
        [
            "# Sequences: temporal against frame by frame",
            "",
            f"`{command.strip()}`",
            "",
            f"Each clip's first {frames} frames at 30 fps, one fixed view (30 degrees of yaw, 5 of pitch), "
            f"weak perspective, {args.noise_px[0]:g} px of mark noise (seed {args.seed}), torso+ends+via, "
            "the clip's own skeleton. Foot skate: the ankles' movement (camera frame) between frames where "
            "the truth's ankle moves less than 1 cm. The defaults were chosen on "
            + ", ".join(TUNING_CLIPS)
            + "; the others are held out.",
            "",
            table,
            "Issue 12's targets, on the held-out clips:",
            "",
            *(f"- {name}: {'met' if ok else 'NOT met'}" for name, ok in checks),
            "",
        ]
    )
    with atomic_folder(out, lambda name: name == "report.md") as scratch:
        (scratch / "report.md").write_text(report, encoding="utf-8")
    print(table)
    for name, ok in checks:
        print(f"{name}: {'met' if ok else 'NOT met'}")
    print(f"wrote {out / 'report.md'}")


@contextlib.contextmanager
def _progress(what: str, total: int | None, quiet: bool) -> Iterator[Any]:
    """A progress bar on stderr, in frames per second, that a failure wipes: the error's
    one line is then all that the terminal shows."""
    from tqdm import tqdm

    bar = tqdm(total=total, unit="frame", desc=what, disable=quiet, file=sys.stderr)
    try:
        yield bar
    except BaseException:
        bar.leave = False
        raise
    finally:
        bar.close()


def _foot_contact(args: argparse.Namespace) -> Any:
    """The ``--foot-*`` options' ``FootContact`` (checked even when off), None without
    ``--foot-contact``."""
    from .errors import InputError
    from .sequence.contact import FootContact

    feet = FootContact(args.foot_speed, args.foot_frames, args.foot_blend, not args.foot_keep_root)
    try:
        feet.check()
    except InputError as e:
        _fail(f"--foot-{e.field.removeprefix('foot_')}: {e.problem}")
    return feet if args.foot_contact else None


def _add_foot_contact(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--foot-contact",
        action="store_true",
        help=f"{what}plant a foot where its mark stays put: its leg re-posed (two-bone IK inside the "
        "limits) so the ankle keeps its place over the interval",
    )
    p.add_argument(
        "--foot-speed",
        type=float,
        default=VIDEO_FOOT["speed"],
        help="foot contact: a mark moving less than this many figure sizes (the marks' extent, px) per "
        "frame is still (default: %(default)s)",
    )
    p.add_argument(
        "--foot-frames",
        type=int,
        default=VIDEO_FOOT["frames"],
        help="foot contact: the fewest still frames that plant a foot (default: %(default)s)",
    )
    p.add_argument(
        "--foot-blend",
        type=int,
        default=VIDEO_FOOT["blend"],
        help="foot contact: frames to ease a planted foot in and out (default: %(default)s)",
    )
    p.add_argument(
        "--foot-keep-root",
        action="store_true",
        help="foot contact, weak perspective: leave the root's depth as solved (by default it follows "
        "the planted feet, as no mark shows it) and only re-pose the legs",
    )


def _cmd_video(args: argparse.Namespace) -> None:
    import time

    from .actor import Actor
    from .outputs import actor_for
    from .sequence import OneEuro, SequenceOptions, Weights, read_marks, solve_sequence, write_sequence
    from .sequence.outputs import parse_outputs

    began = time.perf_counter()
    path = Path(args.input)
    out = Path(args.output)
    pictures = not (path.suffix.lower() == ".jsonl" and not path.is_dir())
    # the overlay on the frames by default only where there are frames: on a marks file's
    # white canvas it costs more than the posing
    outputs = parse_outputs(args.outputs or ",".join((*VIDEO_OUTPUTS, *(("overlay",) if pictures else ()))))
    if args.fps is not None and not 0 < args.fps < float("inf"):
        _fail(f"--fps: must be a positive number of frames per second, got {args.fps:g}")
    feet = _foot_contact(args)
    marks_bytes: bytes | None = None
    frames: Frames | None = None
    if not pictures:
        marked = read_marks(path, args.actor)
        count = len(marked)
        start, end = args.start, count if args.end is None else args.end
        if not 0 <= start < end <= count:
            _fail(
                f"--start/--end: need 0 <= start < end <= {count} (the file's frames), got {start} and {end}"
            )
        marked = type(marked)(marked.header, marked.requests[start:end], marked.interpolated[start:end])
        actor = Actor.load(args.actor) if args.actor else actor_for(marked.header, path.parent)
        fps = VIDEO_DEFAULTS["fps"] if args.fps is None else args.fps
        if (out / "marks.jsonl").is_file() and (out / "marks.jsonl").samefile(path):
            marks_bytes = path.read_bytes()  # the set's own marks file, corrected: it stays in the set
    else:
        marked, frames, marks_bytes, actor = _detect_frames(args, path, out)
        fps = frames.fps
    options = SequenceOptions(
        fps=fps,
        weights=Weights(args.w_fit, args.w_work, args.w_rank, args.w_view, args.w_motion, args.w_flip),
        marks=OneEuro(args.marks_cutoff, args.marks_beta, two_way=True),
        rotations=OneEuro(args.rotations_cutoff, args.rotations_beta, two_way=True),
        root=OneEuro(args.root_cutoff, args.root_beta, two_way=True),
        views=args.views,
        temporal=not args.frame_by_frame,
        unswap=not args.keep_sides,
        depth_m=args.depth_m,
        workers=args.workers,
        depth_band_deg=args.depth_band_deg,
        depth_flip=args.depth_flip,
        foot_contact=feet,
    )
    with _progress("posing", len(marked), args.quiet) as bar:
        seq = solve_sequence(actor, marked, options, lambda done, total: bar.update(done - bar.n))
    written, notes = write_sequence(
        seq,
        out,
        str(path),
        time.perf_counter() - began,
        outputs=outputs,
        marks=marks_bytes,
        backgrounds=None if frames is None else frames.__iter__,
    )
    seconds = time.perf_counter() - began
    print(f"{len(seq.frames)} frames in {seconds:.2f} s ({len(seq.frames) / seconds:.1f} frames/s)")
    if feet is not None:
        before, after = seq.contact_px
        planted = sum(c.end - c.start + 1 for c in seq.contacts)
        print(
            f"foot contact: {len(seq.contacts)} intervals, {planted} frames planted; the legs' marks "
            f"reproject {before:.2f} -> {after:.2f} px where planting moved them"
        )
    for note in notes:
        print(note)
    print(f"wrote {', '.join(str(p) for p in written)}")


def _detect_frames(
    args: argparse.Namespace, path: Path, out: Path
) -> tuple[MarkedFrames, Frames, bytes, Actor]:
    """A video's or a frames folder's marks, detected: the marked frames, the frames, the
    marks file's bytes (``marks.jsonl`` in the set) and the actor."""
    import time

    from .sequence.video import detect_video

    def advance(done: int, total: int | None) -> None:
        bar.total = total
        bar.update(done - bar.n)

    began = time.perf_counter()
    with _progress("detecting", None, args.quiet) as bar:
        video = detect_video(
            path, out, args.actor, fps=args.fps, start=args.start, end=args.end, progress=advance
        )
    seconds = time.perf_counter() - began
    found = video.found
    n = len(found.lines)
    print(f"detected marks in {n} frames in {seconds:.2f} s ({n / seconds:.1f} frames/s)")
    if found.unmarked:
        shown = ", ".join(map(str, found.unmarked[:10])) + (", ..." if len(found.unmarked) > 10 else "")
        print(
            f"sketchpose: note: {len(found.unmarked)} frames without a person (or too little of the torso) "
            f"are interpolated: {shown}",
            file=sys.stderr,
        )
    if found.people:
        print(
            f"sketchpose: note: several people in {len(found.people)} frames: the largest is marked in each",
            file=sys.stderr,
        )
    return video.marked, video.frames, video.marks, video.actor


# sketchpose.sequence's defaults, spelled out so that the parser imports no solver
# (tests/python/test_sequence.py ties them to SequenceOptions and Weights).
VIDEO_WEIGHTS = {"fit": 1.0, "work": 0.1, "rank": 5.0, "view": 5.0, "motion": 0.5, "flip": 20.0}
VIDEO_FILTERS = {"marks": (2.0, 0.02), "rotations": (2.0, 0.5), "root": (2.0, 0.5)}
VIDEO_DEFAULTS = {
    "fps": 30.0,
    "views": 2,
    "depth_m": 4.0,
    "workers": 2,
    "depth_band_deg": 0.0,
    "depth_flip": 3.0,
}
VIDEO_FOOT = {"speed": 0.008, "frames": 5, "blend": 3}  # sequence.contact.FootContact's
VIDEO_OUTPUTS = ("bvh", "glb", "jsonl", "report")  # fps: a marks file's, a folder's


def _add_video(sub: Any) -> None:
    d = argparse.Namespace(**VIDEO_DEFAULTS)
    v = sub.add_parser(
        "video",
        help="pose a video, a folder of frames or a marks file as one smooth animation",
        description="Pose every frame of a video file (mp4, webm, mov, mkv, avi), a folder of numbered "
        "frames (PNG, JPEG) or a marks file (one request v1 per line; a later line may carry only orient "
        "and targets; {} for a frame to interpolate), choose each frame's view and limb solutions over "
        "the whole sequence (Viterbi), then smooth; write animation.bvh, animation.glb, result.jsonl and "
        "report.md and, asked for with --outputs and imageio-ffmpeg installed, overlay.mp4 (README: Video). "
        "A video's or a "
        "folder's marks are found by the photo detector and written as DIR/marks.jsonl, to correct and "
        "pose again; they need pip install 'sketchpose[photo,video]'.",
    )
    v.add_argument("input", help="video file, folder of frames, or marks file (.jsonl)")
    v.add_argument("-o", "--output", required=True, help=f"output folder. {_SET_HELP}")
    v.add_argument("--actor", help="rig file (.bvh, .glb, .gltf) or 'default' (default: the first line's)")
    v.add_argument(
        "--fps",
        type=float,
        default=None,
        help=f"frame rate; a video is resampled to it (default: the video's own; {d.fps:g} for a marks "
        "file or a folder)",
    )
    v.add_argument("--start", type=int, default=0, help="first frame, at --fps (default: %(default)s)")
    v.add_argument("--end", type=int, default=None, help="frame to stop before (default: the last + 1)")
    v.add_argument("--frame-by-frame", action="store_true", help="each frame on its own, nothing smoothed")
    v.add_argument(
        "--keep-sides",
        action="store_true",
        help="keep every frame's left and right labels as given (by default a frame whose marks fit the "
        "frames around it better with left and right swapped, a detector's slip, is renamed)",
    )
    v.add_argument(
        "--views", type=int, choices=(1, 2), default=d.views, help="views per frame (default: %(default)s)"
    )
    for name, what in (
        ("fit", "per px of residual"),
        ("work", "per J of work"),
        ("rank", "per rank below the first"),
        ("view", "for the mirrored view"),
        ("motion", "per cm of joint movement between frames"),
        ("flip", "per limb segment whose depth sign changes between frames"),
    ):
        v.add_argument(
            f"--w-{name}", type=float, default=VIDEO_WEIGHTS[name], help=f"cost {what} (default: %(default)s)"
        )
    for name, (cutoff, beta) in VIDEO_FILTERS.items():
        v.add_argument(
            f"--{name}-cutoff",
            type=float,
            default=cutoff,
            help="One-Euro min cut-off, Hz; inf: off (default: %(default)s)",
        )
        v.add_argument(
            f"--{name}-beta", type=float, default=beta, help="One-Euro beta (default: %(default)s)"
        )
    v.add_argument(
        "--depth-m",
        type=float,
        default=d.depth_m,
        help="weak perspective: camera distance (default: %(default)s)",
    )
    v.add_argument("--workers", type=int, default=d.workers, help="solver threads (default: %(default)s)")
    v.add_argument(
        "--depth-band-deg",
        type=float,
        default=d.depth_band_deg,
        help="depth-sign hold: a limb segment within this angle of the image plane may be mirrored in "
        "depth so that its sign changes less often; 0: off; 30 is the tuned value, slow "
        "(default: %(default)s)",
    )
    v.add_argument(
        "--depth-flip",
        type=float,
        default=d.depth_flip,
        help="depth-sign hold: cost of a sign change against a mirrored frame (default: %(default)s)",
    )
    _add_foot_contact(v, "")
    v.add_argument(
        "--outputs",
        default=None,
        help="the files to write, comma-separated: bvh (animation.bvh), glb (animation.glb), jsonl "
        "(result.jsonl), report (report.md and its plots), overlay (overlay.mp4: the frames with the marks "
        f"and the skeleton; slow on long clips), or all (default: {','.join(VIDEO_OUTPUTS)}, and overlay "
        "from a video or a folder of frames)",
    )
    v.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    v.set_defaults(run=_cmd_video)


def _cmd_serve(args: argparse.Namespace) -> None:
    from . import server

    if not 0 <= args.port <= 65535:
        _fail(f"--port: must be between 0 and 65535, got {args.port}")
    if not 1 <= args.max_upload_mb <= 4096:
        _fail(f"--max-upload-mb: must be between 1 and 4096, got {args.max_upload_mb:g}")
    try:
        server.run(args.host, args.port, max_upload_bytes=int(args.max_upload_mb * 2**20))
    except OSError as e:
        _fail(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}")


def _detected(args: argparse.Namespace, actor: Actor | None = None) -> Any:
    """The marks that ``detect`` finds in ``args.image``; notes (what was left out, how
    many people) go to stderr."""
    from .detect import detect

    marks = detect(Path(args.image), kind=args.kind, person=args.person, actor=actor)
    for note in marks.notes:
        print(f"sketchpose: note: {note}", file=sys.stderr)
    return marks


def _cmd_detect(args: argparse.Namespace) -> None:
    from .atomic import write_json_atomic

    marks = _detected(args)
    out = Path(args.output) if args.output else None
    image = Path(args.image).resolve()
    where = image if out is None else Path(os.path.relpath(image, out.resolve().parent))
    doc = marks.document(where.as_posix())
    if out is None:
        print(json.dumps(doc, indent=2))
        return
    if out.is_dir():
        raise InputError("output", f"{out} is a folder; name the marks file, e.g. {out / 'marks.json'}")
    write_json_atomic(out, doc)
    print(f"wrote {out} ({len(marks.orient)} torso marks, {len(marks.targets)} limb targets)")


def _cmd_photo(args: argparse.Namespace) -> None:
    from .outputs import photo_into

    result, written, marks = photo_into(
        Path(args.image), Path(args.output), args.actor, args.format, kind=args.kind, person=args.person
    )
    for note in marks.notes:
        print(f"sketchpose: note: {note}", file=sys.stderr)
    print(_table(result))
    print(f"wrote {', '.join(str(p) for p in written)}")


def _add_detect(sub: Any) -> None:
    d = sub.add_parser(
        "detect",
        help="find a person's marks in a photo (the optional 'photo' extra)",
        description="Detect a person in a photo (MediaPipe Pose Landmarker, on this machine) and write "
        "request-ready marks with a confidence each: {request, confidence, person, people, face_sites, "
        "notes}. Needs pip install 'sketchpose[photo]'.",
    )
    p = sub.add_parser(
        "photo",
        help="detect a person in a photo and pose the actor to it",
        description="Detect the marks (as 'detect'), pose the actor to them and write result.json, "
        "overlay.png (the marks drawn) and views.png into the output folder. Needs pip install "
        "'sketchpose[photo]'.",
    )
    for c in (d, p):
        c.add_argument("image", help="the photo or drawing (PNG, JPEG, ...)")
        c.add_argument(
            "--kind",
            choices=("photo", "drawing", "auto"),
            default="photo",
            help="photo (MediaPipe, the 'photo' extra), drawing (a drawn figure or stick figure, from its "
            "strokes' skeleton; no extra), or auto (for now: photo) (default: %(default)s)",
        )
        c.add_argument(
            "--person",
            type=int,
            default=None,
            metavar="K",
            help="which person, 1 being the largest (default: 1)",
        )
    d.add_argument("-o", "--output", default=None, help="marks file to write (default: print it)")
    d.set_defaults(run=_cmd_detect)
    p.add_argument("-o", "--output", required=True, help=f"output folder. {_SET_HELP}")
    p.add_argument(
        "--actor",
        default=None,
        metavar="RIG",
        help="a rig file (.bvh, .glb, .gltf; default: the default actor)",
    )
    _format_option(p)
    p.set_defaults(run=_cmd_photo)


def _cmd_batch(args: argparse.Namespace) -> None:
    from .batch import run_batch

    if args.scheduler is not None and args.workers is not None:
        _fail("--workers: the workers of --scheduler's cluster are used; give one or the other")
    out = Path(args.output)
    summary = run_batch(
        Path(args.manifest),
        out,
        scheduler=args.scheduler,
        workers=args.workers,
        formats=args.format,
        image_outside_ok=args.allow_image_outside,
        progress=not args.no_progress,
        on_start=lambda where, n: print(
            f"batch: {n} worker{'s' * (n != 1)} on {'a local cluster' if where == 'local' else where}",
            file=sys.stderr,
            flush=True,
        ),
    )
    failed = f", {summary.failed} failed (see {out / 'failures.jsonl'})" if summary.failed else ", 0 failed"
    speed = (
        f"{summary.items_per_second:.1f} items/s on {summary.workers} worker{'s' * (summary.workers != 1)}"
        if summary.workers
        else "nothing left to pose"
    )
    print(f"batch: {summary.items} items: {summary.done} done, {summary.skipped} skipped{failed}; {speed}")
    print(f"wrote {out / 'summary.json'}")


def _add_batch(sub: Any) -> None:
    b = sub.add_parser(
        "batch",
        help="pose every request of a JSONL manifest on Dask (local or a cluster), resumably",
        description="Pose each item of MANIFEST (JSONL: a request v1 inline per line, or "
        '{"id": ..., "request" | "image" | "video": PATH}) into DIR/<id or line number>/, the files that '
        "`pose`, `photo` or `video` writes with its defaults, each set atomically. Items already done "
        "are skipped; a failing item goes to DIR/failures.jsonl and the "
        "batch goes on; DIR/summary.json holds the counts, items per second and the failures. Runs on "
        "an in-process Dask LocalCluster, or on an existing cluster with --scheduler (README: Batches).",
    )
    b.add_argument("manifest", help="JSONL manifest; relative paths in it are read from its folder")
    b.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    b.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:8786",
        help="an existing Dask scheduler (its workers must see the same paths); default: a local cluster",
    )
    b.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local worker processes (default: one per core, at most 8)",
    )
    _format_option(b)
    b.add_argument(
        "--allow-image-outside",
        action="store_true",
        help="read a request's image.path even where it lies outside the request file's folder",
    )
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(run=_cmd_batch)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sketchpose", description="Pose a 3D character from marks on a 2D picture.")
    parser.add_argument("--version", action=_Version, help="show the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    demo = sub.add_parser(
        "demo",
        help="pose the default actor to the bundled drawing",
        description="Pose the default actor to the bundled child's drawing "
        "(AnimatedDrawings char4) and write result.json, overlay.png, views.png.",
    )
    demo.add_argument(
        "-o", "--output", default="sketchpose-demo", help=f"output folder (default: %(default)s). {_SET_HELP}"
    )
    demo.add_argument("--stature", type=float, default=1.75, help="actor stature in metres (default: 1.75)")
    demo.add_argument("--mass", type=float, default=73.0, help="actor mass in kg (default: 73)")
    _format_option(demo)
    demo.set_defaults(run=_cmd_demo)

    p = sub.add_parser(
        "pose",
        help="pose an actor to a request file",
        description="Run a request (docs/request-v1.md) and write result.json, "
        "overlay.png and views.png into the output folder.",
    )
    p.add_argument("request", help="request JSON file (version 1)")
    p.add_argument("-o", "--output", required=True, help=f"output folder. {_SET_HELP}")
    _format_option(p)
    p.add_argument(
        "--allow-image-outside",
        action="store_true",
        help="read image.path even where it lies outside the request file's folder "
        "(by default only a picture inside it, after resolving links, is read)",
    )
    _rig_options(p, list_units=False)
    p.set_defaults(run=_cmd_pose)
    _add_batch(sub)

    a = sub.add_parser(
        "actor",
        help="show an actor's joints, segments and limits",
        description="Print an actor: its joints, rest pose, segments and limits.",
    )
    a.add_argument("name", help="'default' or a rig file (.bvh, .glb, .gltf)")
    a.add_argument("--json", action="store_true", help="print JSON (units: m, kg, rad)")
    _rig_options(a)
    a.set_defaults(run=_cmd_actor)
    _add_bench(sub)

    c = sub.add_parser(
        "convert",
        help="convert a rig file (BVH, glTF/GLB) to BVH, GLB or a JSON pose",
        description="Read a rig (.bvh, .glb, .gltf) and write its rest pose, or one frame of a BVH "
        "clip, as OUT (.bvh, .glb or .json, chosen by the extension).",
    )
    c.add_argument("input", help="rig file (.bvh, .glb, .gltf), or 'default'")
    c.add_argument("output", help="output file (.bvh, .glb, .json)")
    c.add_argument(
        "--frame", type=int, default=None, help="a BVH clip's frame to write (default: the rest pose)"
    )
    _rig_options(c)
    c.set_defaults(run=_cmd_convert)

    cmp = sub.add_parser(
        "compare",
        help="compare two postures joint by joint",
        description="Compare a pose with a reference, joint by joint, and write compare.csv (one row "
        "per joint, the largest angle first: angle_deg between the two local rotations, world_angle_deg "
        "between the world rotations, bone_deg between the bones' world directions) and compare.png "
        "(both poses, the reference dashed, from the front, side and top). Each of POSE and REFERENCE "
        "is a pose.json (sketchpose pose --format json), a pose the page exported, a saved session "
        "(posed again) or a BVH clip's frame, clip.bvh:FRAME (from 0); both of one rig.",
    )
    cmp.add_argument("pose", help="pose.json, session .json, exported pose .json, or clip.bvh:FRAME")
    cmp.add_argument("reference", help="the reference, in any of the same forms")
    cmp.add_argument("-o", "--output", required=True, help=f"output folder. {_SET_HELP}")
    cmp.add_argument(
        "--actor",
        default="default",
        help="the rig (.bvh, .glb, .gltf) whose joints a pose.json or session names (default: %(default)s)",
    )
    cmp.add_argument("--top", type=int, default=5, help="rows printed (default: %(default)s)")
    _rig_options(cmp)
    cmp.set_defaults(run=_cmd_compare)

    e = sub.add_parser("eval", help="evaluations against ground truth", description="Evaluations.")
    esub = e.add_subparsers(dest="evaluation", required=True, parser_class=_Parser)
    m = esub.add_parser(
        "mocap",
        help="pose frames of real motion-capture clips from random views and compare with the truth",
        description="For sampled frames of BVH clips: project the true joints through random cameras, "
        "add mark noise, pose the clip's own skeleton (or the default actor) and report PA-MPJPE "
        "(first solution and best of k, beside Taylor 2000), per joint, depth flips, missed via "
        "marks, end-effector reprojection, work and time, per clip and overall.",
    )
    m.add_argument("clips", nargs="+", help="BVH clips, or folders searched for *.bvh")
    m.add_argument(
        "--frames",
        type=int,
        default=None,
        help="frames per clip, spread evenly (default: 20); with --sequence the first ones at 30 fps "
        "(default: 300)",
    )
    m.add_argument(
        "--sequence",
        action="store_true",
        help="consecutive frames posed frame by frame and temporally (sketchpose video): PA-MPJPE, "
        "acceleration error, flip rate between frames",
    )
    m.add_argument(
        "--depth-band-deg",
        type=float,
        default=VIDEO_DEFAULTS["depth_band_deg"],
        help="with --sequence: sketchpose video's --depth-band-deg (default: %(default)s)",
    )
    _add_foot_contact(m, "with --sequence: a third mode, temporal with its feet planted: ")
    m.add_argument(
        "--noise-px", type=_list_of(float), default=[2.0], help="mark noise in px, e.g. 0,2,5 (default: 2)"
    )
    m.add_argument(
        "--marks",
        type=_list_of(str, MARK_SETS),
        default=["torso+ends+via"],
        # spelled out: the help must not import the evaluation (a test checks it against MARK_SETS)
        help="mark sets, comma-separated: torso+ends, torso+ends+via, all (default: torso+ends+via)",
    )
    m.add_argument(
        "--camera",
        choices=CAMERAS,
        metavar="MODEL",
        default="weak-perspective",
        help="camera model: %(choices)s (default: %(default)s)",
    )
    m.add_argument("--seed", type=int, default=0, help="random seed of the views and the noise (default: 0)")
    m.add_argument("-k", type=int, default=4, help="solutions per frame; 'best of k' (default: 4)")
    m.add_argument(
        "--rigid-torso",
        action="store_true",
        help="put the truth's spine, neck and clavicles at rest (isolates the limbs from torso bending)",
    )
    m.add_argument(
        "--proportions",
        choices=("actor", "stretch"),
        default="actor",
        help="the posing actor's bone lengths (actor), or its limb bones lengthened up to 1.4x to reach "
        "marks beyond them (stretch) (default: %(default)s)",
    )
    m.add_argument(
        "--actor",
        type=_list_of(str, ACTORS),
        default=["own"],
        # spelled out, as --marks
        help="who poses the marks, comma-separated: own (the clip's skeleton), default (the default "
        "actor, as tall as the clip) (default: own)",
    )
    m.add_argument(
        "-o", "--output", required=True, help="output folder: report.md, results.csv, joints.csv, plots"
    )
    m.set_defaults(run=_cmd_eval_mocap)
    k = esub.add_parser(
        "marks",
        help="detected marks against annotated drawings: PCK, error per joint, left/right swaps",
        description="Detect the marks on each annotated character (the AnimatedDrawings layout: a folder "
        "per character with char_cfg.yaml and texture.png) and report PCK@0.1 and PCK@0.2 of the torso "
        "size, the mean pixel error per joint, left/right swaps, the times and the reprojection of the "
        "default actor posed to the marks; writes report.md, results.json and overlays/.",
    )
    k.add_argument("dataset", help="a character's folder, or a folder of them")
    k.add_argument(
        "--kind", choices=("drawing", "photo"), default="drawing", help="detector (default: %(default)s)"
    )
    k.add_argument("-o", "--output", required=True, help="output folder: report.md, results.json, overlays/")
    k.set_defaults(run=_cmd_eval_marks)
    _add_video(sub)

    s = sub.add_parser(
        "serve",
        help="serve the web app and the JSON API",
        description="Serve the web app (mark a picture, see the actor posed over it) and the JSON "
        "API (/api/pose, /api/actors, /api/health; /api/openapi.json describes it). Prints the URL.",
    )
    s.add_argument("--host", default="127.0.0.1", help="address to listen on (default: %(default)s)")
    s.add_argument("--port", type=int, default=8000, help="port (default: %(default)s; 0: any free port)")
    s.add_argument(
        "--max-upload-mb", type=float, default=50, help="largest request body in MiB (default: %(default)g)"
    )
    s.set_defaults(run=_cmd_serve)
    _add_detect(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> None:
    args = build_parser().parse_args(argv)
    import numpy as np  # every command poses or reads rigs, so it loads NumPy anyway

    np.set_printoptions(suppress=True)
    # A warning that NumPy, SciPy or pygltflib gives while reading a bad file would come
    # before the error line: warnings are held, dropped when the command fails (its one
    # line says what is wrong) and shown once it succeeds. The server shows its own live.
    held = args.run is not _cmd_serve
    with warnings.catch_warnings(record=held) as caught:
        try:
            args.run(args)
        except InputError as e:
            _fail(str(e))
        except OSError as e:
            _fail(f"{e.filename or ''}: {e.strerror or e}".strip(": "))
        except KeyboardInterrupt:
            _fail("interrupted")
        except Exception as e:  # a defect of sketchpose, never the user's input
            _internal_error(e)
    for w in caught or []:
        warnings.showwarning(w.message, w.category, w.filename, w.lineno)


if __name__ == "__main__":
    main()
