"""bench_dp's report: the table of dp.csv (every solve's row with the machine and the
bandwidth test beside it), dp_mdptoolbox_check.csv, and dp.md (the acceptance table of
issue 8, the results per MDP, the verdicts and how each method is run)."""
from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from common import add_machine_columns, cache_bytes, machine_markdown, markdown_table, write_csv


def results_table(rows, info, bandwidth, bound_name):
    """The rows of dp.csv as a table, with the machine and the bandwidth tests in columns."""
    df = pd.DataFrame(rows)
    add_machine_columns(df, info)
    df["bandwidth_bound_test"] = bound_name
    df["bandwidth_bound_GBps"] = bandwidth[bound_name]["median_GBps"]
    df["bandwidth_bound_best_GBps"] = bandwidth[bound_name]["best_GBps"]
    for k, v in bandwidth.items():
        df[f"bandwidth_{k}_GBps"] = v["median_GBps"]
    return df


def write_csvs(out_dir, df, checks):
    """dp.csv and, where pymdptoolbox's check was measured, dp_mdptoolbox_check.csv."""
    write_csv(df, Path(out_dir) / "dp.csv")
    if checks:
        write_csv(pd.DataFrame(checks), Path(out_dir) / "dp_mdptoolbox_check.csv")


def verdicts(df, label, l3_bytes, ours_name="vqmdp_csr", threads=1):
    """Facts dp.md states for one MDP and one of our sweeps (on ``threads`` threads),
    computed from its rows."""
    d = df[df["mdp"] == label].set_index("method")
    ours = d.loc[ours_name]
    peers = d[~d.index.str.startswith("vqmdp")]
    fastest = peers["s_per_sweep"].idxmin()
    undiscounted_peers = peers[peers["gamma"] == 1.0]
    fastest_total = undiscounted_peers["total_s"].idxmin()
    out = {"ours_s": ours["s_per_sweep"], "fastest_peer": fastest,
           "fastest_s": peers.loc[fastest, "s_per_sweep"],
           "per_sweep_ratio": peers.loc[fastest, "s_per_sweep"] / ours["s_per_sweep"],
           "ours_total": ours["total_s"], "ours_sweeps": ours["sweeps"],
           "fastest_total_peer": fastest_total,
           "fastest_total": undiscounted_peers.loc[fastest_total, "total_s"],
           "fastest_total_sweeps": undiscounted_peers.loc[fastest_total, "sweeps"],
           "total_ratio": undiscounted_peers.loc[fastest_total, "total_s"] / ours["total_s"],
           "bound_s": ours["bound_s_per_sweep"],
           "over_bound": ours["s_per_sweep"] / ours["bound_s_per_sweep"],
           "layout_bound_s": ours["layout_bound_s_per_sweep"],
           # the same comparisons on each method's fastest sweep, and the bandwidth of the
           # bound test's fastest repeat: what the load of a shared machine disturbs least
           "best_sweep_ratio": peers["s_per_sweep_min"].min() / ours["s_per_sweep_min"],
           "best_over_best_bound": ours["s_per_sweep_min"] / (
               ours["bytes_per_sweep"] / (ours["bandwidth_bound_best_GBps"] * 1e9)),
           "over_layout_bound": ours["s_per_sweep"] / ours["layout_bound_s_per_sweep"],
           "fits_l3": bool(l3_bytes) and ours["bytes_per_sweep"] < l3_bytes,
           "best_bound_fraction": peers["bound_fraction"].max(),
           "best_bound_method": peers["bound_fraction"].idxmax(),
           # the floor kernels at the sweep's thread count
           "read_floor_s": ours[f"entries_read_{threads}t_s"],
           "products_floor_s": ours[f"entry_products_{threads}t_s"]}
    out["read_floor_over_bound"] = out["read_floor_s"] / out["bound_s"]
    out["floor_over_bound"] = out["products_floor_s"] / out["bound_s"]
    out["over_floor"] = out["ours_s"] / out["products_floor_s"]
    if "vqmdp_separable" in d.index:
        sep = d.loc["vqmdp_separable"]
        out["separable_speedup"] = ours["s_per_sweep"] / sep["s_per_sweep"]
        out["separable_total_speedup"] = ours["total_s"] / sep["total_s"]
    und = d[(d["gamma"] == 1.0)]
    out["worst_dV"] = und["max_abs_dV_vs_ours"].max()
    out["worst_dV_method"] = und["max_abs_dV_vs_ours"].idxmax()
    return out


TARGET_SPEEDUP, TARGET_OVER_BOUND = 1.5, 2.0   # issue 8: >= 1.5x the fastest peer, <= 2x bound


def acceptance(df, args, l3_bytes):
    """One row per MDP and each of our CSR sweeps: the issue's two targets, PASS or FAIL."""
    out = []
    verdict = lambda ok: "PASS" if ok else "FAIL"  # noqa: E731
    for label in df["mdp"].unique():
        for name, threads in (("vqmdp_csr", 1), (f"vqmdp_csr_blocks{args.blocks}", args.threads)):
            v = verdicts(df, label, l3_bytes, name, threads)
            out.append({
                "MDP": label, "our sweep": name, "sweeps": v["ours_sweeps"],
                "ms/sweep": v["ours_s"] * 1e3, "fastest peer": v["fastest_peer"],
                "peer ms/sweep": v["fastest_s"] * 1e3,
                "x faster per sweep": v["per_sweep_ratio"],
                "≥ 1.5x": verdict(v["per_sweep_ratio"] >= TARGET_SPEEDUP),
                "CSR bound ms": v["bound_s"] * 1e3, "time / CSR bound": v["over_bound"],
                "≤ 2x CSR bound": verdict(v["over_bound"] <= TARGET_OVER_BOUND),
                "layout bound ms": v["layout_bound_s"] * 1e3,
                "time / layout bound": v["over_layout_bound"],
                "≤ 2x layout bound": verdict(v["over_layout_bound"] <= TARGET_OVER_BOUND),
                "products floor ms": v["products_floor_s"] * 1e3,
                "floor / CSR bound": v["floor_over_bound"], "time / floor": v["over_floor"],
                "total s": v["ours_total"], "x faster in total": v["total_ratio"],
                "x faster, fastest sweeps": v["best_sweep_ratio"],
                "fastest sweep / CSR bound at best GB/s": v["best_over_best_bound"]})
    return pd.DataFrame(out)


def _faster(ratio):
    """'1.52x faster' or '1.67x slower' for ours, given peer time / our time."""
    return f"{ratio:.2f}x faster" if ratio >= 1 else f"{1 / ratio:.2f}x slower"


def acceptance_markdown(df, args, l3):
    """The acceptance table of issue 8 and one verdict line per MDP."""
    acc = acceptance(df, args, l3)
    L = ["## Acceptance (issue 8)", "",
         f"Targets, per MDP: our general CSR sweep at least {TARGET_SPEEDUP}x faster per sweep "
         f"than the fastest peer, and its time per sweep within {TARGET_OVER_BOUND:g}x of the "
         "memory-bandwidth bound (bytes a sweep must read / measured streaming bandwidth). The "
         "bound is given twice: for the bytes of the plain float64/int32 CSR (*CSR bound*, the "
         "issue's definition) and for the bytes of the compact layout our sweep actually reads "
         "(*layout bound*, lower, so harder to come within 2x of). Two of our sweeps: "
         "`vqmdp_csr`, the serial Fig. 2.5 sweep (the default, one thread), and "
         f"`vqmdp_csr_blocks{args.blocks}`, block Gauss-Seidel on {args.threads} threads (not "
         "Fig. 2.5: it needs more sweeps, so compare the totals too). The peers are "
         "single-threaded. PASS/FAIL is judged on medians, as the issue asks; the last two "
         "columns repeat the comparisons on each method's fastest sweep (and the fastest "
         "repeat of the bandwidth test), which the other jobs on this machine disturb least. "
         "*products floor*: the time, measured in the same run at the sweep's thread count, of "
         "the least work any sweep must do on the CSR arrays, forming every entry's p V(t) "
         "and summing them all (SIMD gathers, reassociated; no rows, rewards, max or writes): "
         "where it is itself above 2x the bound, no sweep that gathers V(t) entry by entry "
         "meets the bound target on this machine.",
         "",
         markdown_table(acc, "{:.3g}"), ""]
    for label in acc["MDP"].unique():
        a = acc[acc["MDP"] == label]
        both = a[(a["≥ 1.5x"] == "PASS") & (a["≤ 2x CSR bound"] == "PASS")]
        strict = both[both["≤ 2x layout bound"] == "PASS"]
        met = [name for name, col in (("speed", "≥ 1.5x"), ("CSR bound", "≤ 2x CSR bound"))
               if (a[col] == "PASS").any()]
        line = (f"- **{label}**: both targets together with the CSR bound "
                + ("**PASS**" if len(both) else "**FAIL**")
                + (f" (met alone by some sweep: {', '.join(met) or 'neither'})" if not len(both)
                   else "")
                + (f" ({', '.join(both['our sweep'])})" if len(both) else "")
                + "; with the layout bound: " + ("**PASS**" if len(strict) else "**FAIL**")
                + (f" ({', '.join(strict['our sweep'])})" if len(strict) else "") + "."
                + ("" if len(both) else
                   " The products floor alone is " + " and ".join(
                       f"{r['floor / CSR bound']:.2f}x the CSR bound at {r['our sweep']}'s "
                       "thread count" for _, r in a.iterrows()) + "."))
        L.append(line)
    return L + [""]


def write_markdown(path, df, checks, bandwidth, bound_name, bound_GBps, info, args):
    """dp.md from dp.csv's table, the check rows, the bandwidth tests and the machine."""
    l3 = cache_bytes().get("L3", 0)
    L = ["# Value iteration: vqmdp against its peers and the memory bandwidth", "",
         "Written by `python benchmarks/bench_dp.py`; every number below comes from that one "
         "run (the CSV beside this file holds them all). The machine is shared with other "
         "jobs: read the ratios, measured minutes apart in one run, more than the absolute "
         f"times (1-minute load average at the start: "
         f"{info.get('load_average_1min_at_start', 'n/a')}, at the end: "
         f"{info.get('load_average_1min_at_end', 'n/a')}, on "
         f"{info.get('usable_cpus', 'n/a')} CPUs).", "",
         *acceptance_markdown(df, args, l3), "## Machine", "", machine_markdown(info), "",
         f"## Streaming bandwidth ({args.bandwidth_gib:g} GiB arrays)", "",
         markdown_table(pd.DataFrame([{"test": k, "median GB/s": v["median_GBps"],
                                       "best GB/s": v["best_GBps"]}
                                      for k, v in bandwidth.items()]), "{:.2f}"), "",
         f"The bound uses the best median read: {bound_name}, {bound_GBps:.2f} GB/s (two "
         "threads: a serial sweep cannot use all of it). Bytes a CSR sweep must move = nnz x "
         "(4 B index + 8 B probability) + (N M + 1) x 8 B row pointers + N M x 8 B rewards + "
         "N x 1 B final-state flags + N x 16 B (V read and written). Bytes our layout "
         "(`SparseMDP.sweep_rows()`, lossless) must move = nnz x (2 B offset to the state, or "
         "4 B index where a successor is 2^15 or more states away, + 2 B code into the table of "
         "distinct probabilities, or 8 B where there are too many of them) + the table once "
         "+ (N + 1) x 8 B state pointers + N M x 2 B row lengths + N M x 8 B rewards + N x 1 B "
         "flags + N x 16 B.", "",
         f"## Results (common stopping test: largest change of a sweep < {args.theta:g})", ""]
    cols = {"method": "method", "sweep": "sweep", "gamma": "γ", "sweeps": "sweeps",
            "s_per_sweep": "s/sweep (median)", "s_per_sweep_min": "min",
            "s_per_sweep_max": "max", "updates_per_s": "successor updates/s",
            "total_s": "total s", "setup_s": "setup s",
            "bound_fraction": "CSR bound / s-per-sweep",
            "layout_bound_fraction": "layout bound / s-per-sweep",
            "peak_tracemalloc_MB": "peak MB (tracemalloc)", "peak_rss_MB": "peak MB (RSS rise)",
            "max_abs_dV_vs_ours": "max abs(V - V_ours)"}
    for label in df["mdp"].unique():
        d = df[df["mdp"] == label].copy()
        d["peak_tracemalloc_MB"] = d["peak_tracemalloc_bytes"] / 1e6
        d["peak_rss_MB"] = d["peak_rss_rise_bytes"] / 1e6
        first = d.iloc[0]
        L += [f"### {label}: N = {first['N']:,}, M = {first['M']}, nnz = {first['nnz']:,}, "
              f"{first['terminal_states']:,} terminal states; "
              f"{first['bytes_per_sweep'] / 1e6:.0f} MB per CSR sweep, bound "
              f"{first['bound_s_per_sweep'] * 1e3:.1f} ms; "
              f"{first['layout_bytes_per_sweep'] / 1e6:.0f} MB per sweep of our layout, bound "
              f"{first['layout_bound_s_per_sweep'] * 1e3:.1f} ms (built in "
              f"{first['layout_build_s']:.2f} s)", "",
              markdown_table(d[list(cols)].rename(columns=cols)), ""]
        notes = []
        ext = d[d["sweeps_extrapolated"]]
        for _, r in ext.iterrows():
            notes.append(f"{r['method']}: too slow to converge here (a sweep takes "
                         f"{r['s_per_sweep']:.1f} s); its per-sweep time comes from "
                         f"{args.gs_sweeps} iteration(s) plus its final pass, its sweep count and "
                         f"total are ours (same order, same test: checked where it runs to the "
                         f"end), and its V is compared with {r['dV_compared_with']}.")
        for _, r in d[d["gamma"] != 1.0].iterrows():
            notes.append(f"{r['method']}: a different problem (γ = {r['gamma']}). Expected gap "
                         f"to the undiscounted V (ours, solved both ways): "
                         f"{r['expected_gap_vs_undiscounted']:.3g}; measured "
                         f"{r['max_abs_dV_vs_ours']:.3g}; against ours on the same discounted "
                         f"problem: {r['max_abs_dV_vs_ours_same_beta']:.3g}.")
        L += [f"- {n}" for n in notes] + ([""] if notes else [])

    L += ["## Verdicts", ""]
    for label in df["mdp"].unique():
        v = verdicts(df, label, l3)
        met = lambda ok: "**met**" if ok else "**not met**"  # noqa: E731
        vb = verdicts(df, label, l3, f"vqmdp_csr_blocks{args.blocks}", args.threads)
        d = df[df["mdp"] == label].set_index("method")
        prev = d.loc["vqmdp_csr_previous"]
        L.append(f"- **{label}**: per sweep, our serial CSR sweep takes {v['ours_s'] * 1e3:.1f} "
                 f"ms, the fastest peer ({v['fastest_peer']}) {v['fastest_s'] * 1e3:.1f} ms: "
                 f"ours is {_faster(v['per_sweep_ratio'])} (target: at least 1.5x faster, "
                 f"{met(v['per_sweep_ratio'] >= 1.5)}). To the tolerance, with "
                 f"{v['ours_sweeps']} Gauss-Seidel sweeps against "
                 f"{v['fastest_total_sweeps']} Jacobi sweeps, ours takes {v['ours_total']:.3g} s "
                 f"and the fastest undiscounted peer ({v['fastest_total_peer']}) "
                 f"{v['fastest_total']:.3g} s: ours is {_faster(v['total_ratio'])}. "
                 f"Bandwidth: our sweep takes {v['over_bound']:.2f}x the "
                 f"{v['bound_s'] * 1e3:.1f} ms CSR bound (target: within 2x, "
                 f"{met(v['over_bound'] <= 2)}) and {v['over_layout_bound']:.2f}x the "
                 f"{v['layout_bound_s'] * 1e3:.1f} ms bound of the bytes our layout reads "
                 f"({met(v['over_layout_bound'] <= 2)}).")
        L.append(f"  Block Gauss-Seidel ({args.blocks} blocks, {args.threads} threads): "
                 f"{vb['ours_s'] * 1e3:.1f} ms per sweep, {_faster(vb['per_sweep_ratio'])} than "
                 f"the fastest peer, {vb['over_bound']:.2f}x the CSR bound and "
                 f"{vb['over_layout_bound']:.2f}x the layout bound; {vb['ours_sweeps']} sweeps "
                 f"(serial: {v['ours_sweeps']}), {vb['ours_total']:.3g} s in total, "
                 f"{_faster(vb['total_ratio'])} than the fastest peer's total and "
                 f"{_faster(v['ours_total'] / vb['ours_total'])} than the serial sweep's.")
        L.append(f"  Floors on the CSR arrays (same run): reading every entry's index and "
                 f"probability takes {v['read_floor_s'] * 1e3:.3g} ms on 1 thread and "
                 f"{vb['read_floor_s'] * 1e3:.3g} ms on {args.threads} "
                 f"({vb['read_floor_over_bound']:.2f}x the CSR bound); forming every entry's "
                 f"product p V(t) as well takes {v['products_floor_s'] * 1e3:.3g} ms and "
                 f"{vb['products_floor_s'] * 1e3:.3g} ms ({vb['floor_over_bound']:.2f}x the "
                 f"bound). The serial sweep takes {v['over_floor']:.2f}x the 1-thread floor, the "
                 f"block sweep {vb['over_floor']:.2f}x the {args.threads}-thread floor.")
        L.append(f"  Before/after in this run: the previous kernel (plain int64/int32/float64 CSR) "
                 f"takes {prev['s_per_sweep'] * 1e3:.1f} ms per sweep "
                 f"({prev['s_per_sweep'] / prev['bound_s_per_sweep']:.2f}x the CSR bound), "
                 f"the serial sweep on the compact layout is "
                 f"{_faster(prev['s_per_sweep'] / v['ours_s'])}, with the same V "
                 f"(max abs difference {prev['max_abs_dV_vs_ours']:.2g}).")
        if v["fits_l3"]:
            L.append(f"  The {df.loc[df['mdp'] == label, 'bytes_per_sweep'].iloc[0] / 1e6:.0f} MB "
                     f"a sweep reads fit in the {l3 >> 20} MiB L3 cache this machine reports, so "
                     "between sweeps they may stay in cache and the DRAM bound is not a hard "
                     f"limit here (the best peer, {v['best_bound_method']}, runs at "
                     f"{v['best_bound_fraction']:.2f} of it).")
        if "separable_speedup" in v:
            L.append(f"  The structured puddle kernel sweeps {v['separable_speedup']:.1f}x faster "
                     f"than the CSR sweep ({v['separable_total_speedup']:.1f}x in total time).")
        L.append(f"  V agreement (γ = 1 methods): worst max abs(V - V_ours) = "
                 f"{v['worst_dV']:.2g} ({v['worst_dV_method']}): "
                 f"{'within' if v['worst_dV'] <= 1e-6 else 'NOT within'} 1e-6. The γ = "
                 f"{args.beta} runs: see the notes under the table.")
    L += ["", "## How each method is run", "",
          "- Sweeps: ours and ValueIterationGS are Gauss-Seidel (in place, ascending states); "
          "scipy, QuantEcon and ValueIteration are Jacobi (a new V from the old), which needs "
          "more sweeps to the same test. Both sweep counts are in the tables as measured.",
          "- vqmdp_csr: `value_iteration(SparseMDP)`, the default serial sweep of Fig. 2.5. It "
          "reads the rows from `SparseMDP.sweep_rows()`, a lossless re-encoding built once "
          "per MDP and cached (its build time is our setup s; its arrays are in model_bytes): "
          "16-bit successor offsets where they fit, 16-bit codes into a table of the distinct "
          "float64 probabilities where there are few, a per-state pointer plus 16-bit row "
          "lengths instead of per-(s, a) row pointers, unsigned indices throughout (no "
          "negative-index wrap in the inner loop). Every row is still summed in entry order, "
          "so V is bit for bit the one of the plain CSR loop (vqmdp_csr_previous, the kernel "
          "this replaced, timed in the same run; its max abs(V - V_ours) is 0).",
          f"- vqmdp_csr_blocks{args.blocks}: `value_iteration(SparseMDP, blocks="
          f"{args.blocks})`, block Gauss-Seidel: the states are cut into {args.blocks} "
          "contiguous blocks of about equal work, swept in parallel (numba prange over the "
          "blocks); each block is swept in place in its own copy of V and reads the other "
          "blocks' values as they stood at the start of the sweep, then the copies are merged. "
          "Same fixed point; the result does not depend on the number of threads or their "
          "timing (tested bit for bit with 1 and 2 threads), but it is not the serial sweep's "
          "V, and it needs more sweeps wherever successors cross the cut. numba's threading "
          f"layer: {info.get('numba_threading_layer', 'n/a')}, with OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', 'unset')} (by default GNU OpenMP's idle "
          "threads spin, and on this shared machine that cost tens of ms per sweep).",
          "- s/sweep: median (min, max) over the sweeps of the timed solves: ours between "
          "successive callbacks (the first sweep, which also sets up, left out); scipy and "
          "QuantEcon's bellman_operator each call timed with its convergence test; "
          "pymdptoolbox between successive calls of its once-per-iteration util.getSpan; "
          "QuantEcon's solve only as total / iterations (one sample per repeat).",
          "- total s: median over repeats of the whole solve to the test, including the "
          "greedy policy as each tool takes it (ours: Eq. 2.12 on the final V, one more "
          "Q computation; QuantEcon: compute_greedy, and solve also builds its MarkovChain; "
          "pymdptoolbox GS: a final Gauss-Seidel pass). setup s: the tool's constructor on "
          "the exported arrays (export itself: the export_s column of the CSV).",
          "- successor updates/s: the nonzeros of the live (non-terminal) rows, the same count "
          "for every method, over the median s/sweep (the peers also touch one self-loop per "
          "terminal state and action).",
          "- Peak memory: for each method one extra run of its setup and "
          f"{args.memory_sweeps} sweeps; *tracemalloc* = peak of what Python/NumPy/SciPy "
          "allocated (numba's own allocations are invisible to it), *RSS rise* = rise of "
          "the process's resident high-water mark over the RSS before the call (reset "
          "through /proc/self/clear_refs), which sees numba's allocations too but only "
          "memory the process had to take from the OS: memory it had freed and reuses is "
          "not counted, so it is a lower bound, 0 where everything fit in reused memory. The "
          "model itself (model_bytes in the CSV) was allocated before and is not included. "
          "The Python Gauss-Seidel has no memory run where it is extrapolated.",
          "- Floors (`_entries_read`, `_entry_products`, numba prange with fastmath so that "
          "they vectorise; median of --floor-repeats calls at 1 and at the sweep's thread "
          "count, on the plain int32/float64 CSR arrays and the converged V): the first only "
          "reads each entry's index and probability, so it shows how much of the streaming "
          "bandwidth a pass over the entries can reach; the second also gathers V at every "
          "successor and sums the products, the part of a sweep that no layout or order "
          "removes. Where successors are scattered over a V larger than the L1 cache, these "
          "gathers, not the stream, set the pace.",
          "- CSR bound / s-per-sweep: the bandwidth bound of a CSR sweep over the method's "
          "measured s/sweep (1 = at the bound); layout bound / s-per-sweep: the same with the "
          "bytes of our compact layout. The structured kernel reads no CSR rows, so for it "
          "this only says how far below the CSR sweep's cost it gets.",
          "- QuantEcon refuses β = 1 in its solvers, so its bellman_operator is swept by hand "
          f"at β = 1, and solve(method='value_iteration') runs at β = {args.beta} with "
          "epsilon chosen so that its stopping test, max abs(Tv - v) < ε(1-β)/(2β), is the "
          "common test.",
          "- pymdptoolbox 4.0b3: its util.check tests `matrix >= 0` on each sparse P[a], which "
          "SciPy evaluates by building an S x S dense boolean array and an S²-entry sparse "
          "matrix. It is replaced (patched for the call only) by sparse_safe_check, the same "
          "conditions and tolerance tested on the stored entries. ValueIterationGS calls "
          "float() on the (1,)-array that a sparse row's dot returns, which NumPy 2 refuses: "
          "P[a] is wrapped so that a row's dot returns a scalar (one extra Python call per "
          "(s, a), small beside the SciPy row slice it wraps). Its discount = 1 warning "
          "(printed) is silenced.", ""]
    if checks:
        c = checks[0]
        L += ["What pymdptoolbox's own check needs, measured on one action's matrix of "
              f"{c['mdp']} (N = {c['N']:,}): {c['seconds_one_action']:.1f} s and "
              f"{c['traced_bytes'] / 1e9:.2f} GB traced ({c['rss_rise_bytes'] / 1e9:.2f} GB "
              f"RSS rise); it runs once per action. It grows as N²: "
              + "; ".join(f"{r['mdp']} (N = {r['N']:,}) would need about "
                          f"{r['traced_bytes'] / 1e9:.0f} GB" for r in checks[1:])
              + f", against {info.get('memory_GB', 'n/a')} GB of memory on this machine "
              "(dp_mdptoolbox_check.csv).", ""]
    Path(path).write_text("\n".join(L) + "\n")

