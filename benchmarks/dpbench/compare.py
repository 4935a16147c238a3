"""Every method on one MDP, as bench_dp compares them: the table of methods (ours and the
peers), the repeats taken round the methods, a peak-memory run of each, V compared with
ours, and the rows of dp.csv with the sweep's bandwidth bound and floors beside each."""
from __future__ import annotations

import numpy as np

from common import peak_memory, spread
from dpbench.floors import (csr_sweep_bytes, layout_build_seconds, layout_sweep_bytes,
                            measure_floors)
from dpbench.mdps import (discounted_as_terminal, separable_mdp_bytes, sparse_mdp_bytes,
                          synthetic_mdp)
from dpbench.ours import run_ours, run_previous_csr
from dpbench.peers import (export, original_check, run_mdptoolbox, run_quantecon_bellman,
                           run_quantecon_solve, run_scipy_jacobi, scaled_check)

from vqmdp.experiments.warmup import compile_kernels


def warm_up():
    """Compile our kernels and QuantEcon's numba helpers on a tiny MDP."""
    compile_kernels()
    tiny = synthetic_mdp(200, 2, 4, 0.2, 1)
    ex = export(tiny)
    run_quantecon_bellman(ex, 1e-3, 5)
    run_quantecon_solve(ex, 1e-3, 5, 0.99)
    run_ours(discounted_as_terminal(tiny, 0.99), 1e-3, 5)
    run_ours(tiny, 1e-3, 5, blocks=2)
    run_previous_csr(tiny, 1e-3, 5)


def bench_mdp(label, sparse, separable, args, repeats, bound_GBps):
    """Rows of dp.csv for one MDP, and its row of dp_mdptoolbox_check.csv ({} where
    pymdptoolbox's own check is not measured)."""
    N, M = sparse.n_states, sparse.n_actions
    theta, big = args.theta, args.max_sweeps
    ex = export(sparse)
    base = {"mdp": label, "N": N, "M": M, "nnz": sparse.nnz,
            "terminal_states": int(sparse.terminal.sum())}
    sweep_bytes = csr_sweep_bytes(sparse)
    bound_s = sweep_bytes / (bound_GBps * 1e9)
    layout_s = layout_build_seconds(sparse)
    layout_bytes = layout_sweep_bytes(sparse)
    layout_bound_s = layout_bytes / (bound_GBps * 1e9)
    ours_bytes = sparse_mdp_bytes(sparse) + sparse.sweep_rows().nbytes

    def with_setup(run, seconds):
        run.setup_seconds = seconds
        return run

    methods = []  # (name, sweep kind, gamma, fn(max_sweeps) -> Run, model bytes, repeats)
    methods.append(("vqmdp_csr", "gauss-seidel", 1.0,
                    lambda k: with_setup(run_ours(sparse, theta, k), layout_s), ours_bytes,
                    repeats))
    methods.append((f"vqmdp_csr_blocks{args.blocks}",
                    f"block gauss-seidel ({args.blocks} blocks, {args.threads} threads)", 1.0,
                    lambda k: with_setup(run_ours(sparse, theta, k, blocks=args.blocks),
                                         layout_s), ours_bytes, repeats))
    methods.append(("vqmdp_csr_previous", "gauss-seidel (previous kernel)", 1.0,
                    lambda k: run_previous_csr(sparse, theta, k), sparse_mdp_bytes(sparse),
                    repeats))
    if separable is not None:
        methods.append(("vqmdp_separable", "gauss-seidel rows", 1.0,
                        lambda k: run_ours(separable, theta, k), separable_mdp_bytes(separable),
                        repeats))
    per_action_bytes = ex.nbytes["per_action"] + ex.nbytes["reward"]
    qe_bytes = ex.nbytes["rows"] + ex.nbytes["reward"] + ex.nbytes["sa_indices"]
    methods += [
        ("scipy_jacobi", "jacobi", 1.0, lambda k: run_scipy_jacobi(ex, theta, k),
         per_action_bytes, repeats),
        ("quantecon_bellman_operator", "jacobi", 1.0,
         lambda k: run_quantecon_bellman(ex, theta, k), qe_bytes, repeats),
        (f"quantecon_solve_vi_beta{args.beta}", "jacobi", args.beta,
         lambda k: run_quantecon_solve(ex, theta, k, args.beta), qe_bytes, repeats),
        ("mdptoolbox_ValueIteration", "jacobi", 1.0,
         lambda k: run_mdptoolbox(ex, theta, k, False), per_action_bytes, repeats),
    ]
    gs_full = N <= args.gs_full_max_states
    methods.append(("mdptoolbox_ValueIterationGS", "gauss-seidel (python)", 1.0,
                    lambda k: run_mdptoolbox(ex, theta, k if gs_full else args.gs_sweeps, True),
                    per_action_bytes, 1))

    rows, runs = [], {}
    # the repeats go round the methods (ours, peers, ours, ...), so that a change of the
    # machine's load falls on all of them alike; the Python Gauss-Seidel runs once
    all_solves = {name: [] for name, *_ in methods}
    for rep in range(max(m[-1] for m in methods)):
        for name, kind, gamma, fn, model_bytes, reps in methods:
            if rep < reps:
                all_solves[name].append(fn(big))
    for name, kind, gamma, fn, model_bytes, reps in methods:
        solves = all_solves[name]
        runs[name] = solves[-1]
        # peak memory of setup + a short solve (every allocation of a sweep is made in the
        # first ones; the tool's end-of-solve work still runs); not for the Python
        # Gauss-Seidel where even that takes minutes (it allocates V, Vprev and R's columns)
        traced, rss = np.nan, np.nan
        if name != "mdptoolbox_ValueIterationGS" or gs_full:
            traced, rss, _ = peak_memory(lambda: fn(args.memory_sweeps))
        rows.append({**base, "method": name, "sweep": kind, "gamma": gamma, "solves": solves,
                     "model_bytes": model_bytes, "peak_tracemalloc_bytes": traced,
                     "peak_rss_rise_bytes": rss, "repeats": reps})
        print(f"{label} {name}: {solves[-1].sweeps} sweeps, "
              f"{np.median([r.seconds for r in solves]):.3f} s", flush=True)
    V_ours = runs["vqmdp_csr"].V
    floors = measure_floors(sparse, V_ours, args.floor_repeats, args.threads)

    # ours on the same discounted problem as QuantEcon's solve (reference, one run)
    disc = discounted_as_terminal(sparse, args.beta)
    run_d = run_ours(disc, theta, big)
    run_d.V = V_disc = run_d.V[:N]  # without the extra absorbing state
    expected_gap = float(np.abs(V_disc - V_ours).max())
    rows.append({**base, "method": f"vqmdp_csr_beta{args.beta}", "sweep": "gauss-seidel",
                 "gamma": args.beta, "solves": [run_d],
                 "model_bytes": sparse_mdp_bytes(disc), "peak_tracemalloc_bytes": np.nan,
                 "peak_rss_rise_bytes": np.nan, "repeats": 1})
    del disc

    out = []
    for r in rows:
        solves, name = r.pop("solves"), r["method"]
        run = solves[-1]
        s = spread(np.concatenate([x.sweep_seconds for x in solves]))
        solve_s = [x.seconds for x in solves]
        extrapolated = name == "mdptoolbox_ValueIterationGS" and not gs_full
        compared = "ours converged"
        if extrapolated:
            # the same sweep order and test as ours: its V after the sweeps run is ours
            # after as many sweeps, and it would need as many sweeps to converge
            k = run.work_sweeps
            V_ref = run_ours(sparse, 1e-300, k).V
            dV = float(np.abs(run.V - V_ref).max())
            compared = f"ours after {k} sweeps"
            sweeps = runs["vqmdp_csr"].sweeps
            total = s["median"] * (sweeps + 1)
        else:
            dV = float(np.abs(run.V - V_ours).max())
            sweeps = run.sweeps
            total = float(np.median(solve_s))
        row = {**r, "sweeps": sweeps, "sweeps_extrapolated": extrapolated,
               "s_per_sweep": s["median"], "s_per_sweep_min": s["min"],
               "s_per_sweep_q1": s["q1"], "s_per_sweep_q3": s["q3"],
               "s_per_sweep_max": s["max"], "sweep_samples": s["n"],
               "updates_per_s": r["nnz"] / s["median"], "total_s": total,
               "total_s_min": float(min(solve_s)) if not extrapolated else np.nan,
               "setup_s": float(np.median([x.setup_seconds for x in solves])),
               "export_s": 0.0 if name.startswith("vqmdp") else ex.seconds,
               "max_abs_dV_vs_ours": dV, "dV_compared_with": compared,
               "bytes_per_sweep": sweep_bytes, "bound_s_per_sweep": bound_s,
               "bound_fraction": bound_s / s["median"],
               "layout_bytes_per_sweep": layout_bytes, "layout_bound_s_per_sweep": layout_bound_s,
               "layout_bound_fraction": layout_bound_s / s["median"],
               "layout_build_s": layout_s, **floors}
        if r["gamma"] != 1.0:
            row["expected_gap_vs_undiscounted"] = expected_gap
            row["max_abs_dV_vs_ours_same_beta"] = float(np.abs(run.V - V_disc).max())
        out.append(row)

    check = original_check(ex, label) if N <= args.original_check_max_states else {}
    return out, check


def bench_all(cases, args, bound_GBps):
    """bench_mdp on every (label, build) of ``cases``, one MDP in memory at a time: the rows
    of dp.csv, and those of dp_mdptoolbox_check.csv (measured up to
    --original-check-max-states, scaled from the first measured one above)."""
    rows, checks = [], []
    for label, build in cases:
        sparse, separable = build()
        reps = args.repeats if sparse.nnz <= args.large_nnz else args.repeats_large
        out, check = bench_mdp(label, sparse, separable, args, reps, bound_GBps)
        rows += out
        if check:
            checks.append(check)
        elif checks:  # the original check's cost grows as N^2: scale the measured one
            checks.append(scaled_check(checks[0], label, sparse.n_states))
        del sparse, separable
    return rows, checks
