"""Value iteration against the tools a user would pick instead, and against memory bandwidth.

Run: python benchmarks/bench_dp.py  (needs the peers: pip install -e ".[bench]")
Writes results/bench/dp.csv, results/bench/dp.md and results/bench/dp_mdptoolbox_check.csv.
``--quick`` runs the smallest MDP only, with one repeat and small bandwidth arrays: a check
that the whole pipeline works (under a minute), not a measurement.

MDPs: the puddle world at N = 100^2 and 200^2 (undiscounted, absorbing goal cells, reward
-1 - penalty) and a synthetic CSR MDP of fixed seed (absorbing terminal states, so value
iteration converges without discounting), twice: successors drawn over all states, and drawn
within a window of --synthetic-window states around each state (as the moves of a grid MDP of
that size reach cells a few rows away); the two differ in nothing else, so the pair shows what
scattered successors cost. Each is exported from our SparseMDP to every
tool's format (terminal cells become self-loops with reward 0) and solved by

- ours: ``vqmdp.dp.value_iteration`` on the SparseMDP: the serial Fig. 2.5 sweep (Gauss-Seidel,
  over the compact lossless layout ``SparseMDP.sweep_rows()``; bit for bit the plain CSR loop),
  the block Gauss-Seidel sweep (``blocks=2``: two contiguous state blocks swept in parallel on
  two threads, each reading the other's values from the start of the sweep), the previous
  plain CSR kernel (kept here as the before of the before/after) and, for the puddle, the
  SeparableGridMDP (the structured kernel);
- scipy.sparse: one CSR matrix per action, ``max_a (R_a + P_a @ V)`` (Jacobi sweeps);
- QuantEcon ``DiscreteDP`` in state-action-pair form with a sparse Q: ``bellman_operator``
  swept at beta = 1 (its solvers refuse beta = 1), and ``solve('value_iteration')`` at
  beta = 0.9999, a slightly different problem (compared with ours on the same discounted
  problem, and its gap to the undiscounted V stated);
- pymdptoolbox ``ValueIteration`` (Jacobi) and ``ValueIterationGS`` (Gauss-Seidel, in Python),
  with its input check replaced by a sparse-safe equivalent and a NumPy 2 shim for GS.

Every method stops when the largest change of a sweep falls below --theta (the same test for
all of them). Timings are medians over repeats; numba compilation is excluded (warm-up).
The hardware bound is the bytes a sweep must read over the streaming read bandwidth measured
in the same run on a 1 GiB array, counted twice: for the plain float64/int32 CSR (the issue's
definition) and for the compact layout our sweep actually reads (fewer bytes, a lower bound).
Two floor kernels, timed in the same run on the CSR arrays, show what a pass over the entries
can reach on this machine: reading them alone, and forming every entry's product p V(t).

This file is the driver; the parts are in dpbench/ (mdps, ours, peers, floors, compare,
report).
"""
from __future__ import annotations

import argparse
import contextlib
import os
import time
from pathlib import Path

# numba picks its threading layer once, when it first starts its threads, and importing
# QuantEcon already does that: set it up before anything imports numba. GNU OpenMP, numba's
# default where it is installed, starts a parallel region fastest (about 75 us against
# workqueue's 160 us here), but by default its idle threads spin, which on this shared machine
# cost tens of ms per parallel sweep: they are told to sleep. Values set outside win.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")
import numba  # noqa: E402

from common import machine_info, memory_GB  # noqa: E402
from dpbench import compare, floors, mdps, report  # noqa: E402

# --quick, besides the smallest puddle world of the default --sizes: no synthetic MDP, one
# repeat, small bandwidth arrays, pymdptoolbox's Python Gauss-Seidel for --gs-sweeps only (it
# takes minutes to converge at 100^2)
QUICK = {"synthetic_states": 0, "repeats": 1, "repeats_large": 1, "bandwidth_gib": 1 / 16,
         "bandwidth_repeats": 3, "floor_repeats": 3, "gs_full_max_states": 0}


def parse_args(argv=None):
    """The command line; with --quick, QUICK's values where no flag gives one."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200], help="puddle n")
    ap.add_argument("--synthetic-states", type=int, default=200_000,
                    help="states of the synthetic MDP (0: none)")
    ap.add_argument("--synthetic-actions", type=int, default=4)
    ap.add_argument("--synthetic-successors", type=int, default=20)
    ap.add_argument("--synthetic-terminal-fraction", type=float, default=0.1)
    ap.add_argument("--synthetic-window", type=int, default=4000,
                    help="also the synthetic MDP with successors within this many states "
                         "around each state (0: not); 4000 is about 9 rows of a 447 x 447 "
                         "grid, the size of the synthetic MDP")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--theta", type=float, default=1e-8, help="common stopping test")
    ap.add_argument("--beta", type=float, default=0.9999, help="QuantEcon solve's discount")
    ap.add_argument("--max-sweeps", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--repeats-large", type=int, default=2, help="repeats above --large-nnz")
    ap.add_argument("--large-nnz", type=float, default=3e7)
    ap.add_argument("--memory-sweeps", type=int, default=3)
    ap.add_argument("--gs-full-max-states", type=int, default=10_000,
                    help="run pymdptoolbox's Python Gauss-Seidel to the end up to this N")
    ap.add_argument("--gs-sweeps", type=int, default=1, help="its iterations above that N")
    ap.add_argument("--original-check-max-states", type=int, default=10_000)
    ap.add_argument("--bandwidth-gib", type=float, default=1.0)
    ap.add_argument("--bandwidth-repeats", type=int, default=7)
    ap.add_argument("--floor-repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--blocks", type=int, default=2, help="blocks of our block Gauss-Seidel")
    ap.add_argument("--out-dir", default="results/bench")
    ap.add_argument("--quick", action="store_true",
                    help="the smallest MDP only, one repeat, small bandwidth arrays: checks "
                         "the pipeline end to end in under a minute (not a measurement)")
    args = ap.parse_args(argv)
    if args.quick:  # the quick values as defaults, so that flags given still win
        ap.set_defaults(sizes=[min(ap.get_default("sizes"))], **QUICK)
        args = ap.parse_args(argv)
    return args


def main(argv=None):
    args = parse_args(argv)
    t_start = time.perf_counter()
    numba.set_num_threads(args.threads)
    info = machine_info(("numpy", "scipy", "numba", "pandas", "quantecon", "pymdptoolbox"))
    if (memory := memory_GB()) is not None:
        info["memory_GB"] = memory
    compare.warm_up()
    info["numba_threading_layer"] = numba.threading_layer()
    info["omp_wait_policy"] = os.environ.get("OMP_WAIT_POLICY", "unset")
    bandwidth = floors.measure_bandwidth(int(args.bandwidth_gib * floors.GIB),
                                         args.bandwidth_repeats)
    bound_name = floors.bound_test(bandwidth)
    bound_GBps = bandwidth[bound_name]["median_GBps"]
    print("bandwidth GB/s:", {k: round(v["median_GBps"], 2) for k, v in bandwidth.items()},
          flush=True)

    rows, checks = compare.bench_all(mdps.cases(args), args, bound_GBps)
    df = report.results_table(rows, info, bandwidth, bound_name)
    out_dir = Path(args.out_dir)
    report.write_csvs(out_dir, df, checks)
    info["bench_seconds"] = round(time.perf_counter() - t_start, 1)
    with contextlib.suppress(OSError):
        info["load_average_1min_at_end"] = round(os.getloadavg()[0], 2)
    report.write_markdown(out_dir / "dp.md", df, checks, bandwidth, bound_name, bound_GBps,
                          info, args)
    print(df[["mdp", "method", "sweeps", "s_per_sweep", "total_s", "bound_fraction",
              "max_abs_dV_vs_ours"]].to_string(index=False))
    print(f"wrote {out_dir / 'dp.csv'} and {out_dir / 'dp.md'} in {info['bench_seconds']} s")


if __name__ == "__main__":
    main()
