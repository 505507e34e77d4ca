"""Speed of `sketchpose video` on given marks: a shared clip's marks (as `eval mocap
--sequence` makes them: one fixed view, weak perspective, 2 px noise, torso+ends+via),
its frames looped into one marks file of N frames, posed temporally on the clip's own
skeleton, end to end from the marks file to the outputs, each run a fresh process.

    .venv/bin/python scripts/bench_sequence.py --frames 10000 --runs 3 -o out/bench-sequence

(`make bench-sequence`). Prints each run's wall time and the command's own stage times,
then the median; `--outputs` is passed to `sketchpose video` (default: its default).
Writes bench-sequence.json into the output folder. No threshold is asserted: the machine
is shared, so the load average before and after each run is printed with it.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from sketchpose.evaluate.sequence import clip_marks, write_marks

CLIP = Path("../shared/data/bvh/cmu_motionbuilder_31j/12_03_walk.bvh")


def looped(lines: list[dict], frames: int) -> list[dict]:
    """``lines`` repeated to ``frames`` lines: the first keeps the request's fields, the
    others carry only their marks."""
    bodies = [{"orient": line["orient"], "targets": line["targets"]} for line in lines]
    return [lines[0], *(bodies[k % len(bodies)] for k in range(1, frames))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10_000)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--clip", type=Path, default=CLIP)
    parser.add_argument("--outputs", default=None, help="sketchpose video --outputs (default: its own)")
    parser.add_argument("-o", "--output", default="out/bench-sequence")
    args = parser.parse_args()
    root = Path(args.output)
    root.mkdir(parents=True, exist_ok=True)
    clip = clip_marks(args.clip.resolve(), None)
    marks = write_marks(looped(clip.lines, args.frames), root / "marks.jsonl")
    exe = Path(sys.executable).with_name("sketchpose")
    command = [str(exe), "video", str(marks), "-o", str(root / "set"), "-q"]
    if args.outputs is not None:
        command += ["--outputs", args.outputs]
    runs = []
    for _ in range(args.runs):
        load = os.getloadavg()[0]
        began = time.perf_counter()
        done = subprocess.run(command, check=True, capture_output=True, text=True)
        wall = time.perf_counter() - began
        stages = (root / "set" / "report.md").read_text() if (root / "set" / "report.md").exists() else ""
        times = next((line for line in stages.splitlines() if line.startswith("- time (s)")), "")
        runs.append({"seconds": round(wall, 3), "load_before": load, "load_after": os.getloadavg()[0]})
        print(f"{wall:.2f} s (load {load:.2f} -> {runs[-1]['load_after']:.2f}) {times[2:]}", flush=True)
        print(done.stdout.strip().splitlines()[0], flush=True)
    median = statistics.median(r["seconds"] for r in runs)
    report = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "frames": args.frames,
        "clip": args.clip.stem,
        "command": command,
        "runs": runs,
        "median_seconds": median,
    }
    (root / "bench-sequence.json").write_text(json.dumps(report, indent=2) + "\n")
    rate = args.frames / median
    print(f"{args.frames} frames of {args.clip.stem}: median {median:.2f} s ({rate:.0f} frames/s)")


if __name__ == "__main__":
    main()
