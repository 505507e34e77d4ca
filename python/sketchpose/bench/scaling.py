"""``sketchpose bench scaling``: time per solve against chain length (2 to 30 joints) on
synthetic chains, with the fitted exponent per method (the paper argues PoseChainTop is
quadratic in the chain length)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from .. import _native
from ..actor import Actor
from ..atomic import write_atomic, write_json_atomic
from ..errors import InputError
from ..request import METHODS
from . import plots
from .experiments import PRINCIPAL_PX, project, random_pose
from .paper import MAX_ITERATIONS, TOLERANCE

LENGTHS = (2, 3, 4, 6, 8, 10, 12, 15, 20, 25, 30)
"""Rotating joints per chain."""
REACH_M = 1.0
"""Every chain is this long at rest, whatever its number of joints."""
SCALE_PX_PER_M = 300.0


def synthetic_actor(joints: int) -> Actor:
    """A root and a straight chain of ``joints`` rotating joints and an effector, bones of
    equal length along -Y, 1 kg each; ball joints (cone 60 deg, twist ±30 deg) alternate
    with hinges (0 to 120 deg)."""
    bone = REACH_M / joints
    out: list[dict[str, Any]] = [
        {
            "name": "Root",
            "parent": None,
            "offset": [0.0, 0.0, 0.0],
            "rest_rotation": [0, 0, 0, 1],
            "mass_kg": 0.0,
            "com_local": [0.0, 0.0, 0.0],
            "limit": {"type": "fixed"},
            "torso": True,
        },
    ]
    for i in range(joints + 1):
        ball = {
            "type": "ball",
            "axis": [0.0, -1.0, 0.0],
            "ref": [0.0, 0.0, 1.0],
            "swing": [math.radians(60), math.radians(60)],
            "twist": [-math.radians(30), math.radians(30)],
        }
        hinge = {"type": "hinge", "axis": [1.0, 0.0, 0.0], "range": [0.0, math.radians(120)]}
        effector = i == joints
        out.append(
            {
                "name": "Effector" if effector else f"J{i}",
                "parent": i,
                "offset": [0.0, 0.0 if i == 0 else -bone, 0.0],
                "rest_rotation": [0, 0, 0, 1],
                "mass_kg": 0.0 if effector else 1.0,
                "com_local": [0.0, -bone / 2, 0.0],
                "limit": {"type": "fixed"} if effector else (ball if i % 2 == 0 else hinge),
                "torso": False,
            }
        )
    return Actor(out, name=f"chain{joints}")


def fit_exponent(lengths: Sequence[float], times: Sequence[float]) -> float | None:
    """The slope of log(time) against log(length), least squares."""
    pairs = [(math.log(n), math.log(t)) for n, t in zip(lengths, times, strict=True) if t and t > 0]
    if len(pairs) < 2:
        return None
    x, y = np.array(pairs).T
    return float(np.polyfit(x, y, 1)[0])


def run_scaling(
    out: Path, trials: int = 20, seed: int = 0, progress: bool = True, log: Callable[[str], None] = print
) -> dict[str, Any]:
    """Writes scaling.json, scaling.png and scaling.md into ``out``; returns the summary."""
    if trials < 1:
        raise InputError("--trials", f"must be at least 1, got {trials}")
    rng = np.random.default_rng(seed)
    methods = tuple(METHODS)
    rows: dict[str, list[dict[str, Any]]] = {m: [] for m in methods}
    bar = tqdm(total=len(LENGTHS) * trials, desc="bench scaling", unit="solve", disable=not progress)
    for n in LENGTHS:
        actor = synthetic_actor(n)
        chain, effector = list(range(1, n + 1)), n + 1
        per: dict[str, list[dict[str, Any]]] = {m: [] for m in methods}
        for _ in range(trials):
            start, goal = random_pose(rng, actor, chain), random_pose(rng, actor, chain)
            placement = (np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3))
            pixel = project("weak-perspective", SCALE_PX_PER_M, actor.forward(goal, *placement)[0][effector])
            for m in methods:
                per[m].append(
                    _native.solve_chain(
                        actor.skeleton,
                        {
                            "chain": chain,
                            "effector": effector,
                            "local_rotations": start,
                            "root_rotation": placement[0],
                            "root_translation": placement[1],
                            "camera": "weak-perspective",
                            "intrinsic": SCALE_PX_PER_M,
                            "principal_px": PRINCIPAL_PX,
                            "pixel": pixel,
                            "max_iterations": MAX_ITERATIONS,
                            "tolerance": TOLERANCE,
                        },
                        method=m,
                        repeats=5,
                    )
                )
            bar.update(1)
        for m in methods:
            rs = per[m]
            rows[m].append(
                {
                    "joints": n,
                    "success_rate": float(np.mean([r["converged"] for r in rs])),
                    "time_us_median": float(np.median([r["time_us"] for r in rs])),
                    "time_us_p95": float(np.percentile([r["time_us"] for r in rs], 95)),
                    "iterations_median": float(np.median([r["iterations"] for r in rs])),
                    "time_per_iteration_us_median": float(
                        np.median([r["time_us"] / max(r["iterations"], 1) for r in rs])
                    ),
                }
            )
    bar.close()
    result = {
        "seed": seed,
        "trials_per_length": trials,
        "lengths": list(LENGTHS),
        "methods": {
            m: {
                "exponent_time_per_solve": fit_exponent(LENGTHS, [r["time_us_median"] for r in rows[m]]),
                "exponent_time_per_iteration": fit_exponent(
                    LENGTHS, [r["time_per_iteration_us_median"] for r in rows[m]]
                ),
                "by_length": rows[m],
            }
            for m in methods
        },
    }
    out.mkdir(parents=True, exist_ok=True)
    plots.scaling(out / "scaling.png", result)
    write_json_atomic(out / "scaling.json", result)
    write_atomic(out / "scaling.md", scaling_report(result))
    log(f"wrote {out / 'scaling.md'}, {out / 'scaling.png'}, {out / 'scaling.json'}")
    return result


def _exp(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def scaling_report(result: dict[str, Any]) -> str:
    lines = [
        "# sketchpose bench scaling",
        "",
        f"Synthetic chains of {result['lengths'][0]} to {result['lengths'][-1]} rotating joints, "
        f"{REACH_M:g} m long, {result['trials_per_length']} random reachable targets each (seed "
        f"{result['seed']}). Exponent: slope of log(median time) against log(joints).",
        "",
        "| method | exponent, time per solve | exponent, time per iteration "
        "| success at 2 / 10 / 30 joints |",
        "|---|---|---|---|",
    ]
    for m, s in result["methods"].items():
        by = {r["joints"]: r for r in s["by_length"]}
        succ = " / ".join(f"{100 * by[n]['success_rate']:.0f} %" for n in (2, 10, 30) if n in by)
        e1, e2 = (_exp(s["exponent_time_per_solve"]), _exp(s["exponent_time_per_iteration"]))
        lines.append(f"| `{m}` | {e1} | {e2} | {succ} |")
    lines += ["", "![Time per solve against chain length](scaling.png)", ""]
    return "\n".join(lines)
