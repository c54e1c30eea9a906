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


def alternating_ms(ours, theirs, repeat=15, warmup=2):
    """(ours, theirs) median ms of two calls timed in turn in one scene, so that the
    machine's drift between runs cancels. Marionette's handlers are off while
    theirs() runs: Blender's side pays nothing for ours (the handlers
    scan every update, whatever changed)."""
    from marionette import dispatch
    from marionette.ik import handlers as ik_handlers
    from marionette.stack import handlers as stack_handlers
    ours_handlers = (stack_handlers, ik_handlers, dispatch)
    times = ([], [])
    for i in range(repeat + warmup):
        for side, fn in enumerate((ours, theirs)):
            if side:
                for h in ours_handlers:
                    h.unregister()
            t0 = time.perf_counter()
            fn()
            elapsed = (time.perf_counter() - t0) * 1e3
            if side:
                for h in ours_handlers:
                    h.register()
            if i >= warmup:
                times[side].append(elapsed)
    return statistics.median(times[0]), statistics.median(times[1])
