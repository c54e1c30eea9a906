"""Timing helpers shared by the benchmarks (they run inside Blender)."""
import statistics
import time


def median_ms(fn, repeat=7, warmup=1):
    """Median wall time of fn() in milliseconds, after `warmup` untimed calls."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)
