"""The ``sketchpose`` command line.

Exit codes: 0 success, 2 bad input or usage (one line on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import __version__, render
from .api import Actor, PoseResult, pose
from .atomic import write_json_atomic
from .demo import DEMO_DIR, demo_request
from .request import PoseRequest, parse_request


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors on one line with exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _fail(message: str) -> NoReturn:
    print(f"sketchpose: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _bones_px(result: PoseResult, actor: Actor, rank: int = 0) -> list[tuple[list[float], list[float]]]:
    pixels = result.orientation.project(result.solutions[rank].positions)
    return [(pixels[p].tolist(), pixels[i].tolist()) for i, p in enumerate(actor.parents) if p is not None]


def _marks(req: PoseRequest) -> list[dict[str, Any]]:
    marks = [{"joint": m.joint, "xy": tuple(m.xy), "kind": "orient"} for m in req.orient]
    for t in req.targets:
        marks.append({"joint": t.joint, "xy": tuple(t.xy), "kind": "target"})
        marks.extend({"joint": v.joint, "xy": tuple(v.xy), "kind": "via"} for v in t.via)
    return marks


def write_outputs(result: PoseResult, req: PoseRequest, actor: Actor, out: Path, image: Path | None) -> None:
    """Writes result.json, overlay.png and views.png into ``out``: all are rendered into a
    scratch folder first and moved into place only when every one succeeded."""
    out.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=".sketchpose-", dir=out))
    try:
        write_json_atomic(scratch / "result.json", result.to_json())
        best = result.solutions[0]
        render.overlay_png(
            scratch / "overlay.png",
            width=req.image.width,
            height=req.image.height,
            image_path=image,
            marks=_marks(req),
            bones_px=_bones_px(result, actor),
            title=f"solution 1 of {len(result.solutions)}: work {best.work_j:.1f} J, "
            f"error {best.error_px:.1f} px",
        )
        render.views_png(
            scratch / "views.png",
            positions=best.positions,
            parents=actor.parents,
            names=actor.names,
            title="posed actor (solution 1)",
        )
        for name in ("result.json", "overlay.png", "views.png"):
            (scratch / name).replace(out / name)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _table(result: PoseResult) -> str:
    o = result.orientation
    lines = [
        f"orientation: residual {o.residual_px:.2f} px over {len(o.residuals_px)} marks "
        f"({len(result.alternatives)} alternative{'s' if len(result.alternatives) != 1 else ''})",
        f"{'rank':>4}  {'work (J)':>9}  {'error (px)':>10}  {'iterations':>10}  {'time (us)':>9}  converged",
    ]
    for s in result.solutions:
        lines.append(
            f"{s.rank:>4}  {s.work_j:>9.2f}  {s.error_px:>10.2f}  {s.iterations:>10d}  "
            f"{s.time_us:>9.1f}  {'yes' if s.converged else 'no'}"
        )
    return "\n".join(lines)


def _read_request(path: Path) -> PoseRequest:
    try:
        text = path.read_bytes()
    except OSError as e:
        _fail(f"cannot read {path}: {e.strerror}")
    return parse_request(text)


def _image_for(req: PoseRequest, base: Path) -> Path | None:
    if req.image.path is None:
        return None
    image = (base / req.image.path).resolve()
    if not image.is_file():
        _fail(f"image.path: {req.image.path} does not exist (relative to {base})")
    return image


def _run(req: PoseRequest, base: Path, out: Path, actor: Actor | None = None) -> None:
    actor = actor or Actor.load(req.actor)
    image = _image_for(req, base)
    result = pose(actor, req)
    write_outputs(result, req, actor, out, image)
    print(_table(result))
    print(f"wrote {out / 'result.json'}, {out / 'overlay.png'}, {out / 'views.png'}")


def _cmd_demo(args: argparse.Namespace) -> None:
    req = demo_request()
    print(f"demo: AnimatedDrawings char4 (MIT), the default actor ({args.stature:.2f} m, {args.mass:.0f} kg)")
    _run(req, DEMO_DIR, Path(args.output), Actor.default(args.stature, args.mass))


def _cmd_pose(args: argparse.Namespace) -> None:
    path = Path(args.request)
    _run(_read_request(path), path.parent, Path(args.output))


def _cmd_actor(args: argparse.Namespace) -> None:
    actor = Actor.load(args.name)
    if args.json:
        print(json.dumps(actor.to_json(), indent=2, allow_nan=False))
        return
    positions = actor.rest_positions()
    print(f"{actor!r}")
    print(f"{'joint':<14} {'parent':<14} {'rest position (m)':>26} {'mass (kg)':>9}  limit")
    for i, j in enumerate(actor.joints):
        parent = "-" if j["parent"] is None else actor.names[j["parent"]]
        pos = " ".join(f"{v:7.3f}" for v in positions[i])
        print(f"{j['name']:<14} {parent:<14} {pos:>26} {j['mass_kg']:>9.2f}  {j['limit']['type']}")


def _cmd_serve(args: argparse.Namespace) -> None:
    from . import server  # the web stack loads only for this command

    if not 0 <= args.port <= 65535:
        _fail(f"--port: must be between 0 and 65535, got {args.port}")
    if not 1 <= args.max_upload_mb <= 4096:
        _fail(f"--max-upload-mb: must be between 1 and 4096, got {args.max_upload_mb:g}")
    try:
        server.run(args.host, args.port, max_upload_bytes=int(args.max_upload_mb * 2**20))
    except OSError as e:
        _fail(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sketchpose", description="Pose a 3D character from marks on a 2D picture.")
    parser.add_argument("--version", action="version", version=f"sketchpose {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    demo = sub.add_parser(
        "demo",
        help="pose the default actor to the bundled drawing",
        description="Pose the default actor to the bundled child's drawing "
        "(AnimatedDrawings char4) and write result.json, overlay.png, views.png.",
    )
    demo.add_argument(
        "-o", "--output", default="sketchpose-demo", help="output folder (default: %(default)s)"
    )
    demo.add_argument("--stature", type=float, default=1.75, help="actor stature in metres (default: 1.75)")
    demo.add_argument("--mass", type=float, default=73.0, help="actor mass in kg (default: 73)")
    demo.set_defaults(run=_cmd_demo)

    p = sub.add_parser(
        "pose",
        help="pose an actor to a request file",
        description="Run a request (docs/request-v1.md) and write result.json, "
        "overlay.png and views.png into the output folder.",
    )
    p.add_argument("request", help="request JSON file (version 1)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.set_defaults(run=_cmd_pose)

    a = sub.add_parser(
        "actor",
        help="show an actor's joints, segments and limits",
        description="Print an actor: its joints, rest pose, segments and limits.",
    )
    a.add_argument("name", help="actor name ('default')")
    a.add_argument("--json", action="store_true", help="print JSON (units: m, kg, rad)")
    a.set_defaults(run=_cmd_actor)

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
    return parser


def main(argv: Sequence[str] | None = None) -> None:
    args = build_parser().parse_args(argv)
    np.set_printoptions(suppress=True)
    try:
        args.run(args)
    except ValueError as e:  # every input error of the package is a ValueError subclass
        _fail(str(e).splitlines()[0] if str(e) else type(e).__name__)
    except OSError as e:
        _fail(f"{e.filename or ''}: {e.strerror or e}".strip(": "))
    except KeyboardInterrupt:
        _fail("interrupted")


if __name__ == "__main__":
    main()
