"""Per-method statistics of a set of solves."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def _mean(values: Sequence[float]) -> float | None:
    return float(np.mean(values)) if len(values) else None


def _std(values: Sequence[float]) -> float | None:
    return float(np.std(values)) if len(values) else None


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def _p95(values: Sequence[float]) -> float | None:
    return float(np.percentile(values, 95)) if len(values) else None


def summarise(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success rate, posing error (mm), work (J) over successes and over all, iterations
    and time per solve of one method's runs (dicts from ``_native.solve_chain``)."""
    ok = [r for r in runs if r["converged"]]
    work_ok = [r["work_j"] for r in ok]
    work_all = [r["work_j"] for r in runs]
    errors_mm = [1000.0 * r["error_m"] for r in runs]
    times = [r["time_us"] for r in runs]
    return {
        "solves": len(runs),
        "success_rate": len(ok) / len(runs) if runs else 0.0,
        "work_mean": _mean(work_ok),
        "work_std": _std(work_ok),
        "work_mean_all": _mean(work_all),
        "work_std_all": _std(work_all),
        "error_mean": _mean(errors_mm),
        "error_median": _median(errors_mm),
        "error_px_mean": _mean([r["error_px"] for r in runs]),
        "iterations_median": _median([r["iterations"] for r in ok]),
        "iterations_median_all": _median([r["iterations"] for r in runs]),
        "time_us_median": _median(times),
        "time_us_p95": _p95(times),
        "time_to_success_us_median": _median([r["time_us"] for r in ok]),
    }


def ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b == 0 else a / b
