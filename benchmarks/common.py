"""What the benchmarks share: medians of repeated runs, timed sweeps, spreads, peak memory,
the machine, markdown tables and CSV output, the solved puddle map."""
import gc
import os
import platform
import statistics
import time
import tracemalloc
from importlib import metadata
from pathlib import Path

import numpy as np


def repeat_times(fn, repeats):
    """(seconds of each of ``repeats`` calls, the last result)."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def median_time(fn, repeats):
    """(median seconds over ``repeats`` calls, the last result)."""
    times, out = repeat_times(fn, repeats)
    return statistics.median(times), out


def timed_sweeps(sweep, theta, max_sweeps):
    """Seconds of each call of ``sweep()``, which does one sweep and returns its largest
    change, until that change falls below ``theta`` or ``max_sweeps`` calls were made."""
    times = []
    for _ in range(max_sweeps):
        t = time.perf_counter()
        delta = sweep()
        times.append(time.perf_counter() - t)
        if delta < theta:
            break
    return times


def spread(samples):
    """median, min, quartiles and max of timing samples (NaN when there are none)."""
    x = np.asarray(samples, dtype=np.float64)
    if x.size == 0:
        return {k: float("nan") for k in ("median", "min", "q1", "q3", "max")} | {"n": 0}
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    return {"median": float(med), "min": float(x.min()), "q1": float(q1), "q3": float(q3),
            "max": float(x.max()), "n": int(x.size)}


def _proc_status(key):
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def peak_rss_gib() -> float:
    """This process's resident-memory high-water mark [GiB] (NaN where unknown)."""
    hwm = _proc_status("VmHWM")
    return hwm / 2**30 if hwm is not None else float("nan")


def peak_memory(fn):
    """(tracemalloc peak bytes, RSS high-water-mark rise in bytes, result) of one call.

    tracemalloc sees what Python and NumPy allocate (SciPy's arrays too) but not what numba
    kernels allocate inside nopython code; the RSS rise sees everything the process touched,
    measured by resetting the kernel's high-water mark (Linux /proc/self/clear_refs) before
    the call. Either is NaN where it cannot be measured.
    """
    gc.collect()
    rss_before = _proc_status("VmRSS")
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets VmHWM to the current RSS
        can_reset = True
    except OSError:
        can_reset = False
    tracemalloc.start()
    try:
        out = fn()
        _, traced_peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    hwm = _proc_status("VmHWM")
    rss_rise = (hwm - rss_before) if (can_reset and hwm is not None and rss_before is not None) \
        else float("nan")
    return float(traced_peak), float(rss_rise), out


def _version(dist):
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def cache_bytes():
    """{"L1d": bytes, "L2": ..., "L3": ...} of cpu0's data and unified caches (Linux sysfs)."""
    out = {}
    base = "/sys/devices/system/cpu/cpu0/cache"
    try:
        for entry in sorted(os.listdir(base)):
            if not entry.startswith("index"):
                continue
            read = lambda name: open(os.path.join(base, entry, name)).read().strip()  # noqa: E731
            if read("type") == "Instruction":
                continue
            size = read("size")
            scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(size[-1], 1)
            name = f"L{read('level')}" + ("d" if read("type") == "Data" else "")
            out[name] = int(size.rstrip("KMG")) * scale
    except (OSError, ValueError):
        pass
    return out


def memory_GB():
    """The machine's total memory in GB (Linux /proc/meminfo), None where it cannot be read."""
    try:
        return round(int(open("/proc/meminfo").read().split()[1]) * 1024 / 1e9, 1)
    except (OSError, ValueError, IndexError):
        return None


def machine_info(packages=("numpy", "scipy", "numba", "pandas")):
    """CPU model and cores (from /proc/cpuinfo), caches, Python, library versions, numba
    threads."""
    import numba

    model = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    info = {"cpu_model": model, "logical_cpus": os.cpu_count(),
            "usable_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
            else os.cpu_count(),
            "caches": ", ".join(f"{k} {v >> 10} KiB" for k, v in cache_bytes().items()),
            "python": platform.python_version(), "numba_threads": numba.get_num_threads()}
    for p in packages:
        info[p] = _version(p)
    try:
        load = os.getloadavg()
        info["load_average_1min_at_start"] = round(load[0], 2)
    except OSError:
        pass
    return info


def _fmt(v, float_format):
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else float_format.format(v)
    return str(v)


def markdown_table(df, float_format="{:.4g}"):
    """A DataFrame as a GitHub markdown table (no tabulate dependency)."""
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "---|" * len(df.columns)
    rows = ["| " + " | ".join(_fmt(v, float_format) for v in row) + " |"
            for row in df.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


def machine_markdown(info):
    """The machine_info dict as a markdown bullet list."""
    return "\n".join(f"- {k}: {v}" for k, v in info.items())


def add_machine_columns(df, info):
    """Every entry of the machine_info dict as a column ``machine_<key>`` of ``df``."""
    for k, v in info.items():
        df[f"machine_{k}"] = v


def write_csv(df, path, float_format="%.6g"):
    """``df`` to ``path`` (its folder made where missing), without the index."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, index=False, float_format=float_format)


def puddle_map_arguments(ap, n):
    """The flags of a benchmark on the solved n x n puddle map: --n, --repeats (medians over
    that many runs) and --threads (numba's)."""
    ap.add_argument("--n", type=int, default=n)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)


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


def horizontal_table(d, n):
    """The horizontal blocking (Eq. 3.31) of the n x n map and the distortion ``d`` laid out
    per vector by it."""
    from vqmdp.vq import distortion as vqd
    from vqmdp.vq.blocking import Blocking

    blocking = Blocking.horizontal((n, n))
    return blocking, vqd.blocked(d, blocking)


def job_benchmark(task, rule_name):
    """The first row of a Snakemake job's benchmark file, results/benchmarks/<task>/<name>.tsv
    (wall time ``s``, peak ``max_rss`` in MB, ...)."""
    import pandas as pd

    root = Path(__file__).resolve().parents[1]
    return pd.read_csv(root / "results" / "benchmarks" / task / f"{rule_name}.tsv",
                       sep="\t").iloc[0]
