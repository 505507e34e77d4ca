"""The benchmark figures (matplotlib, Agg): labelled axes with units, one colour per method."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..atomic import atomic_path

Runs = Mapping[str, Sequence[Mapping[str, Any]]]
FLOOR_MM = 1e-4
"""Errors below this are drawn at it (log axes)."""


def _colours(methods: Sequence[str]) -> dict[str, Any]:
    cmap = plt.get_cmap("tab10")
    return {m: cmap(i) for i, m in enumerate(methods)}


def _save(fig: Any, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def error_vs_time(path: Path, runs: Runs, tolerance: float) -> None:
    """Fig. 7: each solve's posing error against its computation time, per method."""
    colours = _colours(list(runs))
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for m, rs in runs.items():
        t = np.array([r["time_us"] for r in rs])
        e = np.maximum(np.array([1000.0 * r["error_m"] for r in rs]), FLOOR_MM)
        rate = np.mean([r["converged"] for r in rs])
        ax.scatter(t, e, s=10, alpha=0.35, color=colours[m], label=f"{m} ({100 * rate:.0f} % success)")
        ax.scatter(
            [np.median(t)], [np.median(e)], s=140, marker="X", color=colours[m], edgecolors="black", zorder=5
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("computation time per solve (µs, log scale)")
    ax.set_ylabel("posing error: effector to ray (mm, log scale)")
    ax.set_title(
        f"Posing error against computation time (success: error < {tolerance:g} x chain length)\n"
        "dots: solves; X: each method's median; errors below 1e-4 mm drawn at 1e-4"
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    _save(fig, path)


def work_by_method(path: Path, runs: Runs) -> None:
    """Physical work of the successful solves, per method (box: quartiles; triangle: mean)."""
    methods = list(runs)
    data = [[r["work_j"] for r in runs[m] if r["converged"]] or [np.nan] for m in methods]
    labels = [f"{m}\n{100 * np.mean([r['converged'] for r in runs[m]]):.0f} % success" for m in methods]
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.boxplot(data, showmeans=True, showfliers=True, flierprops={"markersize": 3})
    ax.set_xticks(range(1, len(methods) + 1), labels, fontsize=8)
    ax.set_ylabel("physical work Σ m g |Δh| (J)")
    ax.set_xlabel("method (successful solves only)")
    ax.set_title("Physical work to reach the target ray (box: quartiles, line: median, triangle: mean)")
    ax.grid(True, axis="y", alpha=0.3)
    _save(fig, path)


def error_curves(runs: Sequence[Mapping[str, Any]], cap: int) -> np.ndarray:
    """Per solve, the error (mm) after 0..cap iterations: the start, the trace, then its last
    value (the solve had stopped)."""
    out = np.empty((len(runs), cap + 1))
    for i, r in enumerate(runs):
        trace = [r["start_error_m"], *r["trace_m"]]
        out[i, : len(trace)] = trace[: cap + 1]
        out[i, len(trace) :] = trace[-1]
    return 1000.0 * out


def convergence(path: Path, runs: Runs, cap: int) -> None:
    """Median posing error and share of solves converged against the iteration."""
    colours = _colours(list(runs))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.8))
    k = np.arange(cap + 1)
    for m, rs in runs.items():
        curves = np.maximum(error_curves(rs, cap), FLOOR_MM)
        left.plot(k, np.median(curves, axis=0), color=colours[m], label=m)
        done = np.array([len(r["trace_m"]) if r["converged"] else cap + 1 for r in rs])
        right.plot(k, [np.mean(done <= i) for i in k], color=colours[m], label=m)
    left.set_yscale("log")
    left.set_xscale("symlog", linthresh=10)
    left.set_xlabel("iteration (linear to 10, then log)")
    left.set_ylabel("median posing error (mm, log scale)")
    left.set_title("Error against iteration")
    right.set_xscale("symlog", linthresh=10)
    right.set_xlabel("iteration (linear to 10, then log)")
    right.set_ylabel("share of solves converged")
    right.set_ylim(0, 1)
    right.set_title("Success against iteration")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    _save(fig, path)


def scaling(path: Path, result: Mapping[str, Any]) -> None:
    """Median time per solve and per iteration against the number of joints (log-log), with
    the fitted exponents."""
    methods = list(result["methods"])
    colours = _colours(methods)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
    panels = (
        (left, "time_us_median", "exponent_time_per_solve", "median time per solve (µs, log scale)"),
        (
            right,
            "time_per_iteration_us_median",
            "exponent_time_per_iteration",
            "median time per iteration (µs, log scale)",
        ),
    )
    for ax, key, exponent, label in panels:
        for m in methods:
            s = result["methods"][m]
            n = [r["joints"] for r in s["by_length"]]
            e = s[exponent]
            ax.plot(
                n,
                [r[key] for r in s["by_length"]],
                marker="o",
                color=colours[m],
                label=f"{m} (exponent {e:.2f})" if e is not None else m,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(result["lengths"], [str(n) for n in result["lengths"]])
        ax.minorticks_off()
        ax.set_xlabel("rotating joints in the chain (log scale)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    left.set_title("Time per solve against chain length")
    right.set_title("Time per iteration against chain length")
    _save(fig, path)
