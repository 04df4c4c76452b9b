"""The timing both OpenCV comparison scripts use: the median of repeated calls after one warm-up."""

import statistics
import time


def median_ms(f, repeat):
    """The median wall time of `repeat` calls of `f`, in milliseconds, after one unmeasured call."""
    f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return 1000 * statistics.median(times)
