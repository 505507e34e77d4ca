"""``sketchpose bench paper``: the paper's §5 experiments for every method (Table 1,
Fig. 7), written as report.md, table1.csv, three figures and summary.json."""

from __future__ import annotations

import csv
import io
import platform
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tqdm import tqdm

from .. import _native
from ..actor import Actor
from ..atomic import write_atomic, write_json_atomic
from ..errors import InputError
from ..request import METHODS
from . import plots
from .experiments import CHAINS, SKETCH_SHARE, SKETCH_SPREAD, Experiment, make_experiments
from .report import paper_report
from .stats import ratio, summarise

TABLE1_CAPS = (1, 10, 50, 100, 150, 200, 250)
"""Iteration caps of the paper's Table 1."""
MAX_ITERATIONS = 100
"""The iteration cap of every main solve (``SolverOptions::default``)."""
TOLERANCE = 1e-3
"""Success: the effector within this fraction of the chain's length of its ray."""
REPEATS = 5
"""Each timed solve runs this many times; its time is the median."""

OUTPUTS = (
    "report.md",
    "table1.csv",
    "fig7_error_vs_time.png",
    "work_by_method.png",
    "convergence.png",
    "summary.json",
)


def _solve(actor: Actor, method: str, e: Experiment, max_iterations: int, **kw: Any) -> dict[str, Any]:
    problem = e.problem(max_iterations=max_iterations, tolerance=TOLERANCE)
    return _native.solve_chain(actor.skeleton, problem, method=method, **kw)


def run_experiments(
    actor: Actor, experiments: list[Experiment], methods: tuple[str, ...], progress: bool = True
) -> tuple[dict[str, list[dict[str, Any]]], dict[int, dict[str, list[dict[str, Any]]]]]:
    """Every method on every experiment: the main solves (cap 100, timed, traced) and the
    solves at each Table 1 cap (work and success only)."""
    runs: dict[str, list[dict[str, Any]]] = {m: [] for m in methods}
    capped: dict[int, dict[str, list[dict[str, Any]]]] = {c: {m: [] for m in methods} for c in TABLE1_CAPS}
    bar = tqdm(total=len(experiments), desc="bench paper", unit="exp", disable=not progress)
    for e in experiments:
        for m in methods:
            r = _solve(actor, m, e, max_iterations=MAX_ITERATIONS, repeats=REPEATS, trace=True)
            r |= {"experiment": e.index, "chain": e.chain_name, "joints": e.joints, "sketch": e.sketch}
            runs[m].append(r)
            for cap in TABLE1_CAPS:
                c = _solve(actor, m, e, max_iterations=cap)
                capped[cap][m].append({"work_j": c["work_j"], "converged": c["converged"]})
        bar.update(1)
    bar.close()
    return runs, capped


def table1_rows(
    capped: dict[int, dict[str, list[dict[str, Any]]]], methods: tuple[str, ...]
) -> list[dict[str, Any]]:
    rows = []
    for cap in TABLE1_CAPS:
        row: dict[str, Any] = {"iterations": cap}
        for m in methods:
            s = summarise(
                [
                    {**c, "error_m": 0.0, "error_px": 0.0, "iterations": 0, "time_us": 0.0}
                    for c in capped[cap][m]
                ]
            )
            row[f"{m}_work_mean"] = s["work_mean"]
            row[f"{m}_work_std"] = s["work_std"]
            row[f"{m}_success_rate"] = s["success_rate"]
        rows.append(row)
    return rows


def _csv(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow(
            {k: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}
        )
    return buf.getvalue()


def summary(
    runs: dict[str, list[dict[str, Any]]], rows: list[dict[str, Any]], seed: int, count: int
) -> dict[str, Any]:
    methods = {m: summarise(r) for m, r in runs.items()}
    by_kind = {
        m: {
            kind: summarise([x for x in r if x["sketch"] == (kind == "sketch")])["success_rate"]
            for kind in ("reachable", "sketch")
        }
        for m, r in runs.items()
    }
    by_chain = {
        m: {name: summarise([x for x in r if x["chain"] == name])["success_rate"] for name in CHAINS}
        for m, r in runs.items()
    }
    # Paired: only the experiments both methods solved, so that the work compares like with like.
    paired = {}
    for m in runs:
        if m == "posechain":
            continue
        both = [
            (a, b)
            for a, b in zip(runs["posechain"], runs[m], strict=True)
            if a["converged"] and b["converged"]
        ]
        paired[m] = {
            "experiments": len(both),
            "work_ratio": ratio(sum(a["work_j"] for a, _ in both), sum(b["work_j"] for _, b in both)),
        }
    pc, jac = methods["posechain"], methods["jacobian"]
    return {
        "seed": seed,
        "experiments": count,
        "max_iterations": MAX_ITERATIONS,
        "tolerance": TOLERANCE,
        "sketch_share": SKETCH_SHARE,
        "sketch_spread": SKETCH_SPREAD,
        "units": {"work": "J", "error": "mm (effector to ray)", "error_px": "px", "time": "us"},
        "machine": {"python": platform.python_version(), "processor": platform.machine()},
        "methods": methods,
        "success_by_kind": by_kind,
        "success_by_chain": by_chain,
        "paired_with_posechain": paired,
        "ratios": {
            "work_posechain_over_jacobian": ratio(pc["work_mean"], jac["work_mean"]),
            "time_to_success_posechain_over_jacobian": ratio(
                pc["time_to_success_us_median"], jac["time_to_success_us_median"]
            ),
            "time_median_posechain_over_jacobian": ratio(pc["time_us_median"], jac["time_us_median"]),
            "iterations_posechain_over_jacobian": ratio(pc["iterations_median"], jac["iterations_median"]),
        },
        "table1": rows,
    }


def run_paper(
    out: Path,
    experiments: int = 250,
    seed: int = 0,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Runs the experiments and writes ``OUTPUTS`` into ``out``; returns the summary."""
    if experiments < 1:
        raise InputError("--experiments", f"must be at least 1, got {experiments}")
    actor = Actor.default()
    methods = tuple(METHODS)
    exps = make_experiments(actor, experiments, seed)
    runs, capped = run_experiments(actor, exps, methods, progress)
    rows = table1_rows(capped, methods)
    result = summary(runs, rows, seed, experiments)
    out.mkdir(parents=True, exist_ok=True)
    plots.error_vs_time(out / "fig7_error_vs_time.png", runs, TOLERANCE)
    plots.work_by_method(out / "work_by_method.png", runs)
    plots.convergence(out / "convergence.png", runs, MAX_ITERATIONS)
    write_atomic(out / "table1.csv", _csv(rows))
    write_json_atomic(out / "summary.json", result)
    write_atomic(out / "report.md", paper_report(result))
    log(f"wrote {', '.join(str(out / name) for name in OUTPUTS)}")
    return result
