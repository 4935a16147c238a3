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


def solved_puddle(n, threads):
    """Kernels compiled, the n x n puddle map solved, and its state-value distortion d(s, a)
    (the start of every VQ benchmark)."""
    import numba

    from vqmdp import dp
    from vqmdp.experiments.warmup import compile_kernels
    from vqmdp.tasks import puddle
    from vqmdp.vq import distortion as vqd

    numba.set_num_threads(threads)
    compile_kernels()
    model = puddle.build_model(n)
    result = dp.value_iteration(model, theta=1e-6)
    return model, result, vqd.state_value_distortion(model, result.V, result.policy)
