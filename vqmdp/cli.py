"""Command line: ``vqmdp run``, ``vqmdp validate``, ``vqmdp inspect``, ``vqmdp export``,
``vqmdp compress``, ``vqmdp puddle``."""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np


def _validate(args) -> int:
    from .config import ConfigError, load_config

    try:
        load_config(args.config)
    except ConfigError as err:
        print(f"{args.config}: {err}", file=sys.stderr)
        return 2
    print(f"{args.config}: valid")
    return 0


def _inspect(args) -> int:
    from pathlib import Path

    from . import store

    run = None
    if (Path(args.store) / "run.json").is_file():    # an 8-D map's Lloyd folder
        return _lloyd_progress(Path(args.store))
    if (Path(args.store) / "store.zarr").is_dir():   # an 8-D value iteration's folder
        run, args.store = Path(args.store), str(Path(args.store) / "store.zarr")
    group = store.open_store(args.store)
    attrs = dict(group.attrs)
    print(f"store: {args.store}")
    print(f"kind: {attrs.get('kind', '?')}   task: {attrs.get('task', '?')}")
    shown = ("n", "n_states", "n_actions", "size_bits", "sweeps", "vqmdp_version", "code_hash",
             "created")
    if "grid" in attrs and "axes" in attrs["grid"]:
        axes = attrs["grid"]["axes"]
        print("grid: " + ", ".join(f"{a['name']} {len(a['edges']) - 1} cells "
                                    f"[{a['edges'][0]:g}, {a['edges'][-1]:g})" for a in axes))
    elif "grid" in attrs:
        print("grid: " + json.dumps(attrs["grid"]))
    for key in shown:
        if key in attrs:
            print(f"{key}: {attrs[key]}")
    other = {k: v for k, v in attrs.items() if k not in ("kind", "task", "grid") + shown}
    if other:
        print("parameters: " + json.dumps(other, sort_keys=True))
    print("arrays:")
    for name in sorted(group.array_keys()):
        arr = group[name]
        nbytes = int(np.prod(arr.shape)) * arr.dtype.itemsize
        print(f"  {name:<18} {str(arr.dtype):<8} shape {tuple(arr.shape)} chunks {tuple(arr.chunks)}"
              f" {nbytes * 8:,} bit")
    if run is not None:
        _value_iteration_progress(run, attrs)
    if args.verify:
        report = store.verify_store(args.store)
        bad = [r for r in report if r[2] != "ok"]
        print("checksums:")
        for name in sorted({r[0] for r in report}):
            mine = [r for r in report if r[0] == name]
            ok = sum(r[2] == "ok" for r in mine)
            print(f"  {name:<18} {ok} of {len(mine)} chunks ok")
        for name, chunk, status in bad:
            print(f"  {name} chunk {chunk}: {status}")
        print(f"total: {len(report) - len(bad)} of {len(report)} chunks ok")
        return 1 if bad else 0
    return 0


def _value_iteration_progress(path, attrs) -> None:
    """Where an 8-D scoring value iteration stands: its sweeps, Delta and what remains."""
    from pathlib import Path

    path = Path(path)
    history = json.loads((Path(path) / "history.json").read_text())
    n_slabs = int(attrs["n_slabs"])
    print(f"sweeps finished: {len(history)}"
          + ("   (finished store)" if attrs["kind"] == "scoring_vi8" else ""))
    for h in history[-10:]:
        print(f"  sweep {h['sweep']:>5} ({h.get('kind', 'full'):>10}): delta "
              f"{h['delta_steps']:>8.2f} steps, {h['states_changed']:>11,} states changed, "
              f"{h['seconds']:8.1f} s")
    if history:
        total = sum(h["seconds"] for h in history)
        print(f"computation so far: {total:,.0f} s ({total / 3600:.2f} h)")
    if attrs["kind"] == "scoring_vi8_work":
        sweep = len(history) + 1
        marks = Path(path) / "progress" / f"sweep-{sweep:05d}"
        done = set()
        for mark in marks.glob("slabs-*.json"):
            done |= {r["slab"] for r in json.loads(mark.read_text())}
        print(f"sweep {sweep} in progress: {len(done)} of {n_slabs} slabs done, "
              f"{n_slabs - len(done)} to do")


def _lloyd_progress(path) -> int:
    """Where the compression of the 8-D scoring map stands: its stages and its pass."""
    from .experiments.scoring_vq import progress

    p = progress(path)
    print(f"Lloyd folder: {path}   ({'finished' if p['finished'] else 'in progress'})")
    print(f"measure: {p['measure']}   start: {p['start']}   N_c: {p['n_codewords']}")
    for s in p["stages"]:
        print(f"  N_c = {s['n_codewords']:>5}: {s['iterations']:>3} iterations, total "
              f"{s['total']:,}, {s['seconds']:8.1f} s")
    if p["current"]:
        c = p["current"]
        print(f"N_c = {c['n_codewords']} in progress: iteration {c['iteration'] + 1}, "
              f"{c['groups_done']} of {c['n_groups']} groups of its pass done (as last saved)")
    print(f"half-step maps stored: {p['half_step_maps']}")
    return 0


def _export(args) -> int:
    from .experiments.export_store import export_store

    out = export_store(args.store, args.out, args.prefix, args.n_codewords, args.n_parts)
    print(f"wrote {out['header']} and {out['source']}")
    print(f"map: {out['n_states']:,} states, {out['n_actions']} actions, {out['size_bits']:,} bit")
    print(f"data bytes: {out['data_bytes']:,} (the packed map, ceil(size_bits / 8)); quantiser "
          f"tables: {out['table_bytes']:,}")
    if out["limit_bits"] is not None:
        print(f"limit: {out['limit_bits']:,} bit ({out['limit_bits'] // 8:,} bytes) for the map;"
              f" it takes {out['size_bits'] / out['limit_bits']:.1%}")
    if out["code_bytes"] is None:
        print("code bytes: not measured (needs gcc and size)")
    else:
        print(f"code bytes: {out['code_bytes']:,} (.text of gcc -std=c99 -Os -c, by size -A); "
              f".rodata {out['rodata_bytes']:,}")
    if not args.check:
        return 0
    from pathlib import Path

    from .experiments.export_store import check_export

    states = args.check_states if args.check_states == "all" else int(args.check_states)
    report = check_export(args.store, args.out, args.prefix, args.n_codewords, args.n_parts,
                          states, args.check_points, args.seed, args.compilers.split(","))
    n = report["states"] if report["states"] == "all" else f"{report['states']:,}"
    print(f"check against {report['reference']}: {n} states, {report['points']:,} observations")
    for name, r in report["compilers"].items():
        if r["missing"]:
            print(f"  {name}: not installed, not checked")
            continue
        line = (f"  {name}: compiled in {r['compile_seconds']:.1f} s; {r['states']:,} states, "
                f"{r['action_mismatches']} actions differ; index past the map: "
                f"{r['past_the_end']}")
        if "points" in r:
            line += (f"; {r['points']:,} observations ({r['points_inside']:,} inside), "
                     f"{r['index_mismatches']} state indices and {r['decide_mismatches']} "
                     f"decisions differ")
        if "simulator_index_mismatches" in r:
            line += f", {r['simulator_index_mismatches']} differ from the simulator's index"
        print(line + f" ({r['check_seconds']:.1f} s)")
    if args.report:
        Path(args.report).write_text(json.dumps(report, indent=1))
    print("check: " + ("ok" if report["ok"] else "FAILED"))
    return 0 if report["ok"] else 1


def _compress(args) -> int:
    from .experiments import mapsearch

    grid = ([int(c) for c in args.n_codewords.split(",")] if args.n_codewords
            else mapsearch.DEFAULT_N_CODEWORDS)
    kinds = mapsearch.KINDS if args.kinds == "all" else tuple(args.kinds.split(","))
    leaves = ([int(c) for c in args.leaf_counts.split(",")] if args.leaf_counts
              else mapsearch.DEFAULT_LEAF_COUNTS)
    out = mapsearch.compress(args.store, args.out, budget=args.budget, max_loss=args.max_loss,
                             target_return=args.target_return, kinds=kinds, n_codewords=grid,
                             leaf_counts=leaves, top_blockings=args.top_blockings,
                             full=args.full, lloyd_max_iterations=args.lloyd_max_iterations,
                             vqvi_sweeps=args.vqvi_sweeps)
    print(f"uncompressed map {out['plain_size_bits']:,} bit, -J = {out['plain_minus_J']:.4f}")
    if out["mode"] == "budget":
        print(f"budget: {int(out['limit']):,} bit")
    else:
        print(f"target: -J <= {out['threshold_minus_J']:.4f}")
    best = out["chosen"]
    if best is None:
        print("no map of " + ", ".join(kinds) + " meets it")
    else:
        print(f"chosen: {best['kind']} {best['params']}, {best['size_bits']:,} bit, "
              f"-J = {best['minus_J']:.4f}")
        for kind, r in out["runners_up"].items():
            print(f"  runner-up {kind}: {r['params']}, {r['size_bits']:,} bit, "
                  f"-J = {r['minus_J']:.4f}")
        for kind in out["missing"]:
            near = out["nearest_misses"].get(kind)
            print(f"  {kind}: none meets it" + ("" if near is None else
                  f" (nearest: {near['params']}, {near['size_bits']:,} bit, "
                  f"-J = {near['minus_J']:.4f})"))
    cost = out["cost"]
    print(f"cost: {cost['evaluations']} maps evaluated on {cost['blockings_searched']} "
          f"blockings, {cost['seconds']:.1f} s")
    print(f"wrote {args.out}/answer.json, fronts.csv, fronts.png, tried.csv, chosen.zarr, c/chosen.[ch]")
    return 0 if best is not None else 1


def _puddle(args) -> int:
    from . import dp
    from .samap import StateActionMap
    from .sim import puddle as sim
    from .tasks import puddle

    model = puddle.build_model(args.n, eta=args.eta)
    result = dp.value_iteration(model, theta=args.theta)
    ev = sim.evaluate(result.policy, args.n, sim.start_points(args.starts_per_axis),
                      seed=args.seed, max_steps=args.max_steps)
    out = {"N": args.n ** 2, "size_bits": StateActionMap(result.policy, 4).size_bits,
           "sweeps": result.sweeps, "value_iteration_s": round(result.seconds, 3), **ev.summary()}
    print(json.dumps(out, indent=1))
    return 0


def _run(args) -> int:
    from . import rerun

    with rerun.one_at_a_time(rerun.workflow_directory(args.snakemake_args)):
        try:
            command = rerun.prepare(args.snakemake_args)
        except rerun.Busy as err:
            print(f"vqmdp run: {err}", file=sys.stderr)
            return 3
        except RuntimeError as err:  # snakemake --unlock failed: its own message says why
            print(f"vqmdp run: {err}", file=sys.stderr)
            return 2
        sys.stdout.flush()
        # Snakemake takes this process's place, so Ctrl-C reaches it as if it had been started
        # directly (a parent that waited would kill it and leave the locks behind)
        os.execv(command[0], command)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="vqmdp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", aliases=["resume"],
                       help="run Snakemake with these arguments; after a kill, the same command "
                            "resumes (stale locks removed, --rerun-incomplete)")
    p.set_defaults(func=_run)
    p = sub.add_parser("validate", help="check a workflow config against the schema")
    p.add_argument("config")
    p.set_defaults(func=_validate)
    p = sub.add_parser("inspect", help="print what a store holds")
    p.add_argument("store")
    p.add_argument("--verify", action="store_true", help="read every chunk and check its checksum")
    p.set_defaults(func=_inspect)
    p = sub.add_parser("export", help="write a map store as a C header and source")
    p.add_argument("store", help="a map store, or results/ball/chosen.json")
    p.add_argument("--format", choices=["c"], default="c")
    p.add_argument("--out", required=True, help="folder for <prefix>.h and <prefix>.c")
    p.add_argument("--prefix", default="vqmap", help="C name prefix")
    p.add_argument("--n-codewords", type=int, help="which map of a store of several N_c")
    p.add_argument("--n-parts", type=int, default=3,
                   help="partitions of the ball task's chosen map (ball.vq.n_parts)")
    p.add_argument("--check", action="store_true",
                   help="compile the C with each of --compilers and check it against the "
                        "store's map and the quantiser; exit 1 on any difference")
    p.add_argument("--check-states", default="1000000",
                   help="random states checked (default 1,000,000), or 'all'")
    p.add_argument("--check-points", type=int, default=100_000,
                   help="random observations checked (default 100,000)")
    p.add_argument("--compilers", default="gcc,tcc", help="comma-separated (default gcc,tcc)")
    p.add_argument("--seed", type=int, default=0, help="of the check's random states and points")
    p.add_argument("--report", help="write the check's report here (JSON)")
    p.set_defaults(func=_export)
    p = sub.add_parser("compress", help="the best map of every kind under a bit budget, or "
                                          "the smallest that meets a quality target")
    p.add_argument("store", help="a value-iteration store (vi.zarr) with its mdp.zarr beside it "
                   "(going to ball: its tables.zarr)")
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--budget", type=int, help="the size limit [bit]")
    mode.add_argument("--max-loss", type=float,
                      help="the smallest map with -J at most this above the plain map's")
    mode.add_argument("--target-return", type=float,
                      help="the smallest map whose mean return (-(-J)) is at least this")
    p.add_argument("--kinds", default="all",
                   help="comma-separated map kinds, of plain, vq, vq_vi, dlvq, partitioned, "
                        "cart, kdtree, kdtree_vi (default: all)")
    p.add_argument("--leaf-counts", help="the trees' leaf counts, comma-separated")
    p.add_argument("--out", default="budget", help="folder for the results (default: budget)")
    p.add_argument("--top-blockings", type=int, default=4,
                   help="blockings searched, lowest normalised entropy (Eq. 4.4) first")
    p.add_argument("--n-codewords", help="the N_c grid, comma-separated")
    p.add_argument("--lloyd-max-iterations", type=int, default=50)
    p.add_argument("--vqvi-sweeps", type=int, default=20,
                   help="sweeps of VQ value iteration (Fig. 4.5) per map; 0: none")
    p.add_argument("--full", action="store_true",
                   help="search every blocking and evaluate every candidate (the exhaustive "
                        "search the default is checked against)")
    p.set_defaults(func=_compress)
    p = sub.add_parser("puddle", help="solve and evaluate one puddle-world map")
    p.add_argument("--n", type=int, default=40, help="cells per axis (N = n^2)")
    p.add_argument("--eta", type=float, default=1e-7)
    p.add_argument("--theta", type=float, default=1e-6)
    p.add_argument("--starts-per-axis", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-steps", type=int, default=1000)
    p.set_defaults(func=_puddle)
    # every argument that vqmdp does not know goes to Snakemake, in its order
    args, extra = parser.parse_known_args(argv)
    if args.func is _run:
        args.snakemake_args = extra
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        return args.func(args)
    except (ValueError, OSError) as err:
        print(f"vqmdp {args.command}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
