"""Benchmark fixtures: pytest-benchmark's table has no 95th percentile, so this prints it."""

from __future__ import annotations

import pytest


@pytest.fixture
def report_p95(benchmark, capsys):
    yield
    stats = benchmark.stats
    if stats is not None:  # None when benchmarks are disabled: the call ran once, untimed
        data = stats.stats.sorted_data
        median_us, p95_us = stats.stats.median * 1e6, data[int(0.95 * (len(data) - 1))] * 1e6
        with capsys.disabled():
            print(
                f"\n{benchmark.name}: median {median_us:.1f} us, p95 {p95_us:.1f} us over {len(data)} rounds"
            )
