"""Largest difference between two `sketchpose video` result.jsonl files: every joint's
position and rotations, and whether the chosen view and limb solutions agree.

    .venv/bin/python scripts/compare_results.py out/before/result.jsonl out/after/result.jsonl
"""

from __future__ import annotations

import sys

import numpy as np
import orjson


def frames(path: str) -> list[dict]:
    with open(path, "rb") as fh:
        return [orjson.loads(line) for line in fh]


def main() -> None:
    a, b = frames(sys.argv[1]), frames(sys.argv[2])
    assert len(a) == len(b), (len(a), len(b))
    worst, choices = 0.0, 0
    for x, y in zip(a, b, strict=True):
        choices += (x["view"], x["limbs"]) != (y["view"], y["limbs"])
        jx, jy = x["response"]["solutions"][0]["joints"], y["response"]["solutions"][0]["joints"]
        for name, j in jx.items():
            for key in ("position", "local_rotation", "world_rotation"):
                worst = max(worst, float(np.abs(np.subtract(j[key], jy[name][key])).max()))
    print(f"{len(a)} frames: largest difference {worst:.3g}, frames choosing otherwise {choices}")


if __name__ == "__main__":
    main()
