"""Shared by the benchmarks: medians of repeated runs."""
import statistics
import time


def median_time(fn, repeats):
    """(median seconds over ``repeats`` calls, the last result)."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out
