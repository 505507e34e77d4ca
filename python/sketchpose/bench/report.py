"""report.md of ``sketchpose bench paper``: the numbers, and the paper's claims and our
goals checked against them."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def _f(value: float | None, digits: int = 1) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def _pct(value: float | None) -> str:
    return "n/a" if value is None else f"{100 * value:.1f} %"


def headline_table(summary: Mapping[str, Any]) -> str:
    """The per-method table (markdown) that the README and docs/performance.md show."""
    lines = [
        "| method | success | work, successes (J) | work, all (J) | error (mm) | iterations to success "
        "(median) | time per solve, median / p95 (µs) | time to success, median (µs) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m, s in summary["methods"].items():
        lines.append(
            f"| `{m}` | {_pct(s['success_rate'])} | {_f(s['work_mean'])} ± {_f(s['work_std'])} | "
            f"{_f(s['work_mean_all'])} ± {_f(s['work_std_all'])} | {_f(s['error_mean'], 2)} | "
            f"{_f(s['iterations_median'], 0)} | {_f(s['time_us_median'])} / {_f(s['time_us_p95'])} | "
            f"{_f(s['time_to_success_us_median'])} |"
        )
    return "\n".join(lines)


def _verdict(ok: bool | None) -> str:
    return "n/a" if ok is None else ("holds" if ok else "does not hold")


def claims(summary: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """(claim, measured, verdict) for the paper's claims and our goals."""
    m = summary["methods"]
    pc, jac = m["posechain"], m["jacobian"]
    r = summary["ratios"]
    rows = summary["table1"]
    work_at = {row["iterations"]: row["posechain_work_mean"] for row in rows}
    w10, wlast = work_at.get(10), work_at.get(max(work_at))
    settled = None if w10 is None or wlast is None else abs(w10 - wlast) <= 0.01 * max(abs(wlast), 1e-9)
    cp = {row["iterations"]: row["closest-point_work_mean"] for row in rows}
    cp_values = [v for v in cp.values() if v is not None]
    cp_drift = (max(cp_values) - min(cp_values)) / max(min(cp_values), 1e-9) if cp_values else None
    work_ratio = r["work_posechain_over_jacobian"]
    time_ratio = r["time_to_success_posechain_over_jacobian"]
    return [
        (
            "work(posechain) / work(jacobian) ≤ 0.6 (paper: 267.3 / 445.3 = 0.60)",
            f"{_f(work_ratio, 2)} (means over each method's successes; paired: "
            f"{_f(summary['paired_with_posechain']['jacobian']['work_ratio'], 2)} over "
            f"{summary['paired_with_posechain']['jacobian']['experiments']} experiments both solved)",
            _verdict(None if work_ratio is None else work_ratio <= 0.6),
        ),
        (
            "... at an equal or higher success rate",
            f"posechain {_pct(pc['success_rate'])}, jacobian {_pct(jac['success_rate'])}",
            _verdict(pc["success_rate"] >= jac["success_rate"]),
        ),
        (
            "PoseChain's work settles within 10 iterations (Table 1)",
            f"mean work at cap 10: {_f(w10)} J, at cap {max(work_at)}: {_f(wlast)} J",
            _verdict(settled),
        ),
        (
            "the closest-point method's work drifts with the iteration cap (Table 1)",
            f"range of its mean work over the caps: {_pct(cp_drift)} of the smallest",
            _verdict(None if cp_drift is None else cp_drift > 0.05),
        ),
        (
            "time to success ≤ 1/5 of Jacobian's (Fig. 7: 'far lesser computation time')",
            f"median time to success: posechain {_f(pc['time_to_success_us_median'])} µs, "
            f"jacobian {_f(jac['time_to_success_us_median'])} µs, ratio {_f(time_ratio, 2)}",
            _verdict(None if time_ratio is None else time_ratio <= 0.2),
        ),
        (
            "PoseChain needs fewer iterations than Jacobian (§4)",
            f"median iterations to success: posechain {_f(pc['iterations_median'], 0)}, "
            f"jacobian {_f(jac['iterations_median'], 0)}",
            _verdict(
                None
                if pc["iterations_median"] is None or jac["iterations_median"] is None
                else pc["iterations_median"] < jac["iterations_median"]
            ),
        ),
    ]


def table1_markdown(summary: Mapping[str, Any]) -> str:
    methods = list(summary["methods"])
    head = "| iteration cap | " + " | ".join(f"`{m}` work (J)" for m in methods) + " |"
    lines = [head, "|---|" + "---|" * len(methods)]
    for row in summary["table1"]:
        cells = [
            f"{_f(row[f'{m}_work_mean'])} ± {_f(row[f'{m}_work_std'])} ({_pct(row[f'{m}_success_rate'])})"
            for m in methods
        ]
        lines.append(f"| {row['iterations']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def paper_report(summary: Mapping[str, Any]) -> str:
    methods = list(summary["methods"])
    kinds = summary["success_by_kind"]
    chains = summary["success_by_chain"]
    chain_names = list(next(iter(chains.values())))
    lines = [
        "# sketchpose bench paper",
        "",
        f"{summary['experiments']} experiments, seed {summary['seed']}, iteration cap "
        f"{summary['max_iterations']}, success when the effector is within {summary['tolerance']:g} x the "
        f"chain's length of its ray; {_pct(summary['sketch_share'])} of the targets are sketch-like (bones "
        f"off by up to ±{_pct(summary['sketch_spread'])}). Work: Σ m g |Δh| over the segments the chain "
        "carries, joules. Error: the effector's distance to its ray, millimetres. Times are measured "
        "inside Rust (median of 5 identical solves); they vary from run to run, the other numbers do not.",
        "",
        "## Per method",
        "",
        headline_table(summary),
        "",
        "## The paper's claims and our goals",
        "",
        "| claim | measured | verdict |",
        "|---|---|---|",
        *[f"| {c} | {m} | {v} |" for c, m, v in claims(summary)],
        "",
        "## Table 1: mean work (± std) over successes, against the iteration cap (success rate)",
        "",
        table1_markdown(summary),
        "",
        "## Success by target kind and by chain",
        "",
        "| method | reachable | sketch-like | " + " | ".join(chain_names) + " |",
        "|---|---|---|" + "---|" * len(chain_names),
        *[
            f"| `{m}` | {_pct(kinds[m]['reachable'])} | {_pct(kinds[m]['sketch'])} | "
            + " | ".join(_pct(chains[m][c]) for c in chain_names)
            + " |"
            for m in methods
        ],
        "",
        "## Figures",
        "",
        "![Posing error against computation time](fig7_error_vs_time.png)",
        "",
        "![Physical work by method](work_by_method.png)",
        "",
        "![Convergence](convergence.png)",
        "",
    ]
    return "\n".join(lines)
