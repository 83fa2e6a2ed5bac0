"""Timing helper shared by the benchmarks (run them as scripts: ``python benchmarks/bench_X.py``)."""

from __future__ import annotations

import statistics
import time


def median_time(fn, repeat=5):
    """Median wall time of ``repeat`` calls of ``fn`` [s]: the machines are shared, so medians."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
