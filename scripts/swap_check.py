"""How well ``sequence.swap.unswap`` undoes a detector's left/right slips, on real motion.

Each BVH clip's first 300 frames at 30 fps become marks as ``eval mocap --sequence`` makes
them (2 px noise, one view); then runs of 1 to 10 frames, about ``--rate`` of the frames,
get their left and right labels swapped, as a detector's slips would. Reported per clip:
frames swapped back wrongly without any injected slip (false swaps), and, with the slips,
the share of slipped frames renamed back and of clean frames left alone. A measurement tool,
not part of the product: ``.venv/bin/python scripts/swap_check.py ../shared/data/bvh``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sketchpose.evaluate.sequence import clip_marks
from sketchpose.sequence import parse_marks
from sketchpose.sequence.swap import mirror_names, mirrored_request, unswap


def slipped(n: int, rate: float, rng: np.random.Generator) -> np.ndarray:
    out = np.zeros(n, dtype=bool)
    while out.mean() < rate:
        start, length = int(rng.integers(1, n)), int(rng.integers(1, 11))
        out[start : start + length] = True
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--rate", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    totals = np.zeros(4)
    print(
        f"{'clip':40} {'frames':>6} {'false swaps':>11} {'slipped':>8}"
        f" {'renamed back':>12} {'clean kept':>10}"
    )
    for path in sorted(args.folder.rglob("*.bvh")):
        clip = clip_marks(path, args.frames)
        marked = parse_marks([json.dumps(line) for line in clip.lines])
        _, clean = unswap(clip.actor, marked)
        slips = slipped(len(marked), args.rate, rng)
        names = mirror_names(clip.actor)
        requests = [
            mirrored_request(r, names) if s else r for r, s in zip(marked.requests, slips, strict=True)
        ]
        _, found = unswap(clip.actor, type(marked)(marked.header, requests, marked.interpolated))
        found_a = np.array(found)
        back, kept = (found_a & slips).sum(), (~found_a & ~slips).sum()
        print(
            f"{path.stem:40} {len(marked):6d} {sum(clean):11d} {slips.sum():8d} "
            f"{back / max(slips.sum(), 1) * 100:11.1f}% {kept / max((~slips).sum(), 1) * 100:9.1f}%"
        )
        totals += [sum(clean), slips.sum(), back, kept]
    back = totals[2] / max(totals[1], 1) * 100
    print(f"all: false swaps {int(totals[0])}, slipped frames {int(totals[1])}, renamed back {back:.1f}%")


if __name__ == "__main__":
    main()
