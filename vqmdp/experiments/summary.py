"""The thesis's ch. 7 summary tables across tasks (Sec. 7.1-7.2): Tables 7.1-7.4 and 7.7.

Each table reads what the task workflows made; a task whose results are absent gets its row
with ``status = missing`` and the files it lacks, never a made-up value. ``sources`` maps a
task to the paths of its results (the summary rules fill it from each task's own path helpers).

Readings:
- P_same (Table 7.1, "the consistency probability of actions on a pair of adjoining states"):
  the share of pairs of cells adjacent along one axis (index k and k + 1, other axes equal) with
  the same action, **pooled** over all axes (every pair counts once); on a periodic axis the
  last and first cell are adjacent too (angles wrap). Every state of the map counts, final
  ones included. ``p_same_unwrapped`` and ``p_same_per_axis`` are beside it, and
  ``p_same_moore``: every pair of touching cells, diagonals included (up to 5-D). On the puddle
  maps the face reading gives 0.772 (10^2) and 0.966 (200^2), the touching one 0.711 and 0.961,
  against the thesis's 0.69 and 0.96; the text says "adjoining" and no more, so both are
  given and the face reading, the grid's own neighbours, is the headline. The Acrobot's map is
  read on its full grid: the stored half and its mirror (Sec. 5.3.1).
- Table 7.1's VQ map is each task's chosen map: puddle world, Table 4.3's row (the DLVQ map,
  after VQ value iteration, of the finer map whose N_c is tuned to be no worse in -J: the
  thesis's 142 bit and 12.9 kbit, N_c = 3 and 36 of Table 7.2, are Table 4.3's) for the
  coarsest map and for the fine map (N = 200^2 as in the thesis, else the finest map of the
  table; ``config/chapter4.yaml`` tunes 200^2), Table 3.1's choice where no Table 4.3 exists; the
  Acrobot, the smallest VQ map of Table 5.6 that swings up from every start; going to ball, the
  chosen map of Sec. 6.2.4 (chosen.json); scoring, the exported smallest-step map (Sec. 6.5).
  Ratios are the thesis's: effective (VQ size / the coarse map's size) for the puddle world,
  self-compression (VQ size / the same map's size) for the others.
- Tables 7.3 / 7.4: time and memory are the Snakemake ``benchmark:`` files of the rules that
  do DP (transitions and value iteration) and VQ (distortion, clustering, re-optimisation,
  layering); time is the sum of their wall-clock seconds, memory their largest max_rss (MiB
  as psutil counts them, also in bits as the thesis writes memory).
- Table 7.7 (the rule of its caption): per task each measure's maps get one score, the mean of
  the task's cost over the maps every measure has (puddle world: -J in steps over every N and
  N_c of the horizontal maps, Fig. 7.1; Acrobot: average swing-up time over N_c, Table 7.5;
  scoring: steps of the smallest-step and convergent maps, Table 7.6). The lowest score is
  "better" unless another is within ``EVEN_WITHIN`` (2 %) of it, when those are "even"; the
  rest are "worse".
"""
from __future__ import annotations

import itertools
import json
import platform
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..tasks import acrobot_grid as ag
from ..tasks import ball as tb
from ..tasks.ball_blockings import parse_blocking
from ..tasks.acrobot import TORQUES
from ..vq.blocking import Blocking

MISSING = "missing"
EVEN_WITHIN = 0.02
MEASURES = ("state_value", "difference_count", "control_input")
TASKS = ("puddle_coarse", "puddle_fine", "acrobot", "ball", "scoring")
SUMMARY_TABLES = ("table7_1", "table7_2", "table7_3", "table7_4", "table7_7")

# Table 7.1 as printed; the two typos are noted (and corrected in the *_corrected columns)
THESIS_TABLE7_1 = {
    "puddle_coarse": dict(n=2, M=4, N=100, size_bits=200, p_same=0.69, vq_N=400,
                          vq_size_bits=142, ratio=0.71, ratio_kind="effective"),
    "puddle_fine": dict(n=2, M=4, N=4.0e4, size_bits=3.2e5, p_same=0.96, vq_N=1.6e5,
                        vq_size_bits=1.3e4, ratio=0.16, ratio_kind="effective",
                        size_bits_corrected=8.0e4,
                        typo="size printed 3.2e5; 4.0e4 states at 2 bit are 8.0e4"),
    "acrobot": dict(n=4, M=3, N=1.5e7, size_bits=3.0e7, p_same=0.61, vq_N=3.0e7,
                    vq_size_bits=9.3e3, ratio=0.0031, ratio_kind="self",
                    vq_size_bits_corrected=9.3e4,
                    typo="VQ size printed 9.3e3; N_c = 1 is 46,656 x 2 bit = 9.3e4 "
                         "(Table 5.6: 93.3 kbit), as the ratio 0.0031 = 9.3e4 / 3.0e7 says"),
    "ball": dict(n=5, M=38, N=7.7e5, size_bits=4.6e6, p_same=0.39, vq_N=7.7e5,
                 vq_size_bits=6.0e4, ratio=0.013, ratio_kind="self"),
    "scoring": dict(n=8, M=73, N=6.1e8, size_bits=4.3e9, p_same=0.34, vq_N=6.1e8,
                    vq_size_bits=6.9e7, ratio=0.016, ratio_kind="self"),
}
THESIS_TABLE7_2 = {"puddle_coarse": (400, 20, 20, None, 3), "puddle_fine": (160_000, 400, 400, None, 36),
                   "acrobot": (30_233_088, 648, 46_656, None, 1),
                   "ball": (765_450, 630, 405, 3, 8), "scoring": (610_829_100, 15_876, 38_475, None, 256)}
# Table 7.3: DP; Table 7.4: VQ -- (time as printed, seconds low, seconds high, CPU, memory bits)
THESIS_TABLE7_3 = {"puddle": ("21 min (N = 400^2)", 21 * 60, 21 * 60, "1.5 GHz", 4e6),
                   "acrobot": ("17 h", 17 * 3600, 17 * 3600, "1.5 GHz", 2e9),
                   "ball": ("25 min", 25 * 60, 25 * 60, "3.6 GHz", 3e6),
                   "scoring": ("10 days", 10 * 86400, 10 * 86400, "3.2 GHz, 2 processes", 2e9)}
THESIS_TABLE7_4 = {"puddle": ("PNN, Lloyd, VI, DLVQ", "33 min", 33 * 60, 33 * 60, "not given", 9e6),
                   "acrobot": ("Lloyd", "7-38 min", 7 * 60, 38 * 60, "1.5 GHz", 8e9),
                   "ball": ("PNN with partitioning", "4.5-163 min", 270, 163 * 60, "3.6 GHz", 1e8),
                   "scoring": ("Lloyd", "20.9-63.3 h", 20.9 * 3600, 63.3 * 3600, "3.2 GHz", 9e10)}
THESIS_TABLE7_7 = {"puddle": ("better", "worse", "worse"), "acrobot": ("better", "even", "worse"),
                   "scoring": ("even", "even", "not compared")}


# ----------------------------------------------------------------------------- P_same
def p_same(policy, shape, periodic) -> dict:
    """Share of adjacent pairs with the same action: pooled, pooled without the wrap pairs,
    and per axis (with wrap)."""
    a = np.asarray(policy).reshape(shape)
    same = pairs = same_open = pairs_open = 0
    per_axis = []
    for k, wrap in enumerate(periodic):
        n = a.shape[k]
        if n < 2:
            per_axis.append(float("nan"))
            continue
        lo = np.take(a, np.arange(n - 1), axis=k)
        hi = np.take(a, np.arange(1, n), axis=k)
        s, p = int(np.count_nonzero(lo == hi)), lo.size
        same_open, pairs_open = same_open + s, pairs_open + p
        if wrap and n > 2:      # with 2 cells the wrap pair is the same pair again
            s += int(np.count_nonzero(np.take(a, 0, axis=k) == np.take(a, n - 1, axis=k)))
            p += a.size // n
        same, pairs = same + s, pairs + p
        per_axis.append(s / p)
    out = {"p_same": same / pairs, "p_same_unwrapped": same_open / pairs_open,
           "p_same_per_axis": per_axis}
    if len(shape) <= MOORE_MAX_DIMS:
        out["p_same_moore"] = p_same_moore(a, shape, periodic)
    return out


MOORE_MAX_DIMS = 5     # 3^n - 1 neighbours: the 8-D scoring map's 3,280 offsets are too many


def p_same_moore(policy, shape, periodic) -> float:
    """The same share over every pair of cells that touch, diagonals included (each index
    differs by at most one): the reading that comes closer to the thesis's puddle values."""
    a = np.asarray(policy).reshape(shape)
    n = len(shape)
    wraps = [bool(w) and s > 2 for w, s in zip(periodic, shape)]
    same = pairs = 0
    for offset in itertools.product((-1, 0, 1), repeat=n):
        if next((d for d in offset if d), 0) <= 0:      # each unordered pair once
            continue
        rolled = [k for k, d in enumerate(offset) if d and wraps[k]]
        b = np.roll(a, [-offset[k] for k in rolled], axis=rolled) if rolled else a
        lo, hi = [], []
        for k, d in enumerate(offset):
            if d == 0 or wraps[k]:
                lo.append(slice(None))
                hi.append(slice(None))
            else:
                lo.append(slice(0, shape[k] - 1) if d > 0 else slice(1, shape[k]))
                hi.append(slice(1, shape[k]) if d > 0 else slice(0, shape[k] - 1))
        x, y = a[tuple(lo)], b[tuple(hi)]
        same += int(np.count_nonzero(x == y))
        pairs += x.size
    return same / pairs if pairs else float("nan")


def acrobot_full_policy(grid: ag.AcrobotGrid, policy) -> np.ndarray:
    """The map on the whole (theta1, theta2, dtheta1, dtheta2) grid: the stored half, then the
    mirror cells (``acrobot_grid.mirror_cell``: every index reversed) with the torque negated."""
    half = np.asarray(policy).reshape(grid.shape)
    mirrored = (len(TORQUES) - 1 - half)[::-1, ::-1, ::-1, ::-1]
    return np.concatenate([half, mirrored], axis=0)


# ----------------------------------------------------------------------------- benchmarks
def read_benchmark(path) -> dict:
    """One Snakemake benchmark TSV: seconds (the mean of its repeats) and max_rss [MiB]."""
    df = pd.read_csv(path, sep="\t", na_values=["-", "NA"])
    return {"seconds": float(df["s"].mean()),
            "max_rss_mib": float(df["max_rss"].max()) if "max_rss" in df else float("nan")}


def benchmarks(paths) -> dict:
    """Sum of seconds and the largest max_rss over the files that exist; the absent listed."""
    paths = [Path(p) for p in paths]
    present = [p for p in paths if p.is_file()]
    absent = [str(p) for p in paths if not p.is_file()]
    if not present:
        return {"status": MISSING, "missing": ";".join(absent)}
    rows = [read_benchmark(p) for p in present]
    seconds = [r["seconds"] for r in rows]
    rss = max(r["max_rss_mib"] for r in rows)
    return {"status": "ok" if not absent else "partial", "seconds": sum(seconds),
            "seconds_min_job": min(seconds), "seconds_max_job": max(seconds),
            "n_jobs": len(rows), "max_rss_mib": rss, "memory_bits": rss * 2 ** 20 * 8,
            "missing": ";".join(absent)}


# ----------------------------------------------------------------------------- per-task readers
def _need(*paths):
    absent = [str(p) for p in paths if p is None or not Path(p).exists()]
    return {"status": MISSING, "missing": ";".join(absent)} if absent else None


# where Table 7.1's puddle VQ map comes from: the column of its size and of its ratio
PUDDLE_CHOICES = {"table4_3": ("Table 4.3 (tuned DLVQ map after VQ value iteration)",
                               "dlvq_size_bits", "compression_ratio"),
                  "table3_1": ("Table 3.1 (VQ map; no Table 4.3 made)", "vq_size_bits",
                               "effective_compression_ratio")}


def _puddle_choice(src: dict, which: str):
    """(row, its table's name, note) of the map Table 7.1 takes, or (None, None, why)."""
    name = next((k for k in PUDDLE_CHOICES if src.get(k) and Path(src[k]).is_file()), None)
    if name is None:
        return None, None, ";".join(str(src.get(k)) for k in PUDDLE_CHOICES)
    label, size_col, _ = PUDDLE_CHOICES[name]
    t = pd.read_csv(src[name])
    t = t[t[size_col].notna()] if size_col in t else t.iloc[0:0]
    if t.empty:
        return None, None, f"{src[name]} has no compressed map"
    if which == "coarse":
        row, note = t.sort_values("N").iloc[0], "the coarsest map with a choice"
    else:
        if len(t) == 1:
            return None, None, f"only one map of {src[name]} has a choice (the coarse row's)"
        fine = t[t["N"] == 200 ** 2]
        row = fine.iloc[0] if len(fine) else t.sort_values("N").iloc[-1]
        note = "N = 200^2 as the thesis" if len(fine) else "the finest map with a choice"
    return row, name, f"{label}: {note}"


def puddle_rows(src: dict) -> dict:
    """Table 7.1's puddle rows are Table 4.3's (10^2 -> 20^2, N_c = 3, DLVQ 142 bit, 0.71;
    200^2 -> 400^2, N_c = 36, 12.9k, 0.16 in the thesis), Table 3.1's where that is absent."""
    out = {}
    for which in ("coarse", "fine"):
        key = f"puddle_{which}"
        row, name, note = _puddle_choice(src, which)
        if row is None:
            out[key] = {"status": MISSING, "missing": note}
            continue
        n = int(round(np.sqrt(row["N"])))
        vi = src.get("vi", {}).get(str(n))
        miss = _need(vi)
        if miss:
            out[key] = miss
            continue
        _, size_col, ratio_col = PUDDLE_CHOICES[name]
        vq_n, n_c = int(round(np.sqrt(row["vq_N"]))), int(row["vq_n_codewords"])
        out[key] = {"status": "ok", "n": 2, "M": 4, "N": int(row["N"]),
                    "size_bits": int(row["size_bits"]),
                    **p_same(store.read_array(vi, "policy"), (n, n), (False, False)),
                    "vq_N": int(row["vq_N"]), "vq_size_bits": int(row[size_col]),
                    "ratio": float(row[ratio_col]), "ratio_kind": "effective",
                    "note": f"{note}; VQ map from N = {vq_n}^2, N_c = {n_c}",
                    # Table 7.2: horizontal blocking (Eq. 3.31) of the VQ map's grid
                    "t2": (int(row["vq_N"]), vq_n, vq_n, None, n_c)}
    return out


def acrobot_row(src: dict) -> dict:
    miss = _need(src.get("vi"), src.get("table5_6"))
    if miss:
        return miss
    from .acrobot import load_policy

    grid, policy = load_policy(src["vi"])
    t = pd.read_csv(src["table5_6"])
    ok = t[t["successes"] == t["trials"]].sort_values("size_bits")
    if ok.empty:
        return {"status": MISSING, "missing": "no VQ map of Table 5.6 swings up from every start"}
    best = ok.iloc[0]
    full = acrobot_full_policy(grid, policy)
    size = int(policy.size) * 2
    blocking = (grid.n_theta1 // 2 * grid.n_theta2, grid.slice_size)   # Eq. 5.9-5.10
    return {"status": "ok", "n": 4, "M": len(TORQUES), "N": int(policy.size), "size_bits": size,
            **p_same(full, full.shape, (True, True, False, False)),
            "vq_N": int(policy.size), "vq_size_bits": int(best["size_bits"]),
            "ratio": float(best["size_bits"]) / size, "ratio_kind": "self",
            "note": f"smallest map of Table 5.6 that succeeds from every start: N_c = "
                    f"{int(best['n_codewords'])}; P_same on the full grid (stored half and mirror)",
            "t2": (int(policy.size), blocking[0], blocking[1], None, int(best["n_codewords"]))}


def ball_row(src: dict) -> dict:
    miss = _need(src.get("vi"), src.get("chosen"))
    if miss:
        return miss
    attrs = store.read_attrs(src["vi"])
    grid = tb.BallGrid.from_dict(attrs["grid"])
    policy = store.read_array(src["vi"], "policy")
    chosen = json.loads(Path(src["chosen"]).read_text())
    M = len(tb.ACTIONS)
    size = grid.n_states * (M - 1).bit_length()
    n_parts = int(src.get("n_parts", 3))
    part_shape = list(grid.shape)
    part_shape[2] //= n_parts
    blocking = Blocking(tuple(part_shape), parse_blocking(chosen["blocking"]))
    periodic = tuple(a.periodic for a in grid.grid.axes)
    return {"status": "ok", "n": 5, "M": M, "N": grid.n_states, "size_bits": size,
            **p_same(policy, grid.shape, periodic),
            "vq_N": grid.n_states, "vq_size_bits": int(chosen["size_bits"]),
            "ratio": int(chosen["size_bits"]) / size, "ratio_kind": "self",
            "note": f"chosen map ({chosen['rule']}): blocking {chosen['blocking']}, "
                    f"N_c = {chosen['n_codewords']} per partition",
            "t2": (grid.n_states, blocking.n_vectors, blocking.n_elements, n_parts,
                   int(chosen["n_codewords"]))}


def scoring_row(src: dict) -> dict:
    miss = _need(src.get("vq8_map"))
    if miss:
        return miss
    info = json.loads(Path(src["vq8_map"]).read_text())
    from ..tasks import scoring as ts

    grid = ts.ScoringGrid.from_dict(info["grid"])
    b = Blocking(tuple(info["blocking"]["shape"]), tuple(info["blocking"]["widths"]))
    M = int(info["n_actions"])
    size = grid.n_states * (M - 1).bit_length()
    row = {"status": "ok", "n": 8, "M": M, "N": grid.n_states, "size_bits": size,
           "vq_N": grid.n_states, "vq_size_bits": int(info["size_bits"]),
           "ratio": int(info["size_bits"]) / size, "ratio_kind": "self",
           "note": f"exported smallest-step map, N_c = {info['n_codewords']}",
           "t2": (grid.n_states, b.n_vectors, b.n_elements, None, int(info["n_codewords"]))}
    vi8 = src.get("vi8")
    if vi8 is not None and Path(vi8).is_file():
        # the 8-D value iteration's manifest names its store; the map is (slab, state in slab)
        # in Eq. 6.20's order x1, x2, y1, y2, theta1, theta2, r, phi: the two headings wrap
        final = Path(json.loads(Path(vi8).read_text())["store"]) / "store.zarr"
        policy = store.read_array(final, "map").reshape(-1)
        row.update(p_same(policy, grid.shape8, (False,) * 4 + (True, True) + (False,) * 2))
    else:
        row["note"] += "; P_same not computed (no 8-D value iteration, vi8.json)"
    return row


def task_rows(sources: dict) -> dict:
    rows = dict(puddle_rows(sources.get("puddle", {})))
    rows["acrobot"] = acrobot_row(sources.get("acrobot", {}))
    rows["ball"] = ball_row(sources.get("ball", {}))
    rows["scoring"] = scoring_row(sources.get("scoring", {}))
    return rows


# ----------------------------------------------------------------------------- tables
def table7_1(rows: dict, path) -> pd.DataFrame:
    out = []
    for task in TASKS:
        r = rows[task]
        t = THESIS_TABLE7_1[task]
        line = {"task": task, "status": r["status"],
                **{k: r.get(k, np.nan) for k in ("n", "M", "N", "size_bits", "p_same",
                                                 "p_same_unwrapped", "p_same_moore", "vq_N",
                                                 "vq_size_bits",
                                                 "ratio", "ratio_kind")},
                "p_same_per_axis": ";".join(f"{v:.4f}" for v in r.get("p_same_per_axis", [])),
                "p_same_reading": "pooled over axes, periodic axes wrapped",
                "note": r.get("note", ""), "missing": r.get("missing", "")}
        line.update({f"thesis_{k}": v for k, v in t.items()})
        out.append(line)
    df = pd.DataFrame(out)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def table7_2(rows: dict, path) -> pd.DataFrame:
    out = []
    for task in TASKS:
        r = rows[task]
        mine = r.get("t2", (np.nan,) * 5)
        line = {"task": task, "status": r["status"], "N": mine[0], "N_nu": mine[1],
                "N_eps": mine[2], "N_p": mine[3], "N_c": mine[4], "missing": r.get("missing", "")}
        line.update(dict(zip(("thesis_N", "thesis_N_nu", "thesis_N_eps", "thesis_N_p",
                              "thesis_N_c"), THESIS_TABLE7_2[task])))
        out.append(line)
    df = pd.DataFrame(out)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def cpu_name() -> str:
    """This machine's CPU model (the benchmark files carry none)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cost_table(bench: dict, thesis: dict, path, vq: bool) -> pd.DataFrame:
    cpu = cpu_name()
    files, what = ("vq_files", "vq_what") if vq else ("files", "what")
    with_algorithms = vq
    out = []
    for task in ("puddle", "acrobot", "ball", "scoring"):
        spec = bench.get(task, {})
        b = benchmarks(spec.get(files, []))
        if not spec.get(files):
            b = {"status": MISSING, "missing": "no such jobs configured"}
        t = thesis[task]
        line = {"task": task, "status": b["status"], "what": spec.get(what, spec.get("what", "")),
                **{k: b.get(k, np.nan) for k in ("seconds", "seconds_min_job", "seconds_max_job",
                                                 "n_jobs", "max_rss_mib", "memory_bits")},
                "cpu": cpu if b["status"] != MISSING else "", "missing": b.get("missing", "")}
        if with_algorithms:
            line["algorithms"] = spec.get("algorithms", "")
            t = t[1:]
            line["thesis_algorithms"] = thesis[task][0]
        line.update(dict(zip(("thesis_time", "thesis_seconds_low", "thesis_seconds_high",
                              "thesis_cpu", "thesis_memory_bits"), t)))
        # Sec. 7.1.2: the Acrobot's and scoring's memory is the size of their tables
        line["thesis_memory_reading"] = ("sizes of the look-up tables" if task in
                                         ("acrobot", "scoring") else "measured by the OS")
        out.append(line)
    df = pd.DataFrame(out)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def table7_3(bench: dict, path) -> pd.DataFrame:
    """DP: transitions and value iteration."""
    return _cost_table(bench, THESIS_TABLE7_3, path, vq=False)


def table7_4(bench: dict, path) -> pd.DataFrame:
    """VQ: distortion, clustering and what follows (per task's ``algorithms``)."""
    return _cost_table(bench, THESIS_TABLE7_4, path, vq=True)


def verdicts(scores: dict, even_within: float = EVEN_WITHIN) -> dict:
    """Lower is better: the best is 'better' unless others lie within even_within of it
    (then those and the best are 'even'); the rest 'worse'."""
    scores = {m: s for m, s in scores.items() if np.isfinite(s)}
    if not scores:
        return {}
    best = min(scores.values())
    close = {m for m, s in scores.items() if s <= best * (1 + even_within) + 1e-12}
    if len(close) > 1:
        return {m: ("even" if m in close else "worse") for m in scores}
    return {m: ("better" if m in close else "worse") for m in scores}


def measure_scores(task: str, path) -> dict:
    """Each measure's mean cost over the maps every measure has (lower is better)."""
    df = pd.read_csv(path)
    if task == "puddle":
        df = df[df["distortion"].isin(MEASURES)]
        wide = df.pivot_table(index=["N", "n_codewords"], columns="distortion",
                              values="minus_J_steps").dropna()
        return {m: float(wide[m].mean()) for m in wide.columns}
    if task == "acrobot":
        cols = {m: f"{m}_avg_time_s" for m in MEASURES if f"{m}_avg_time_s" in df}
        wide = df[list(cols.values())].dropna()
        return {m: float(wide[c].mean()) for m, c in cols.items()}
    if task == "scoring":
        df = df[df["measure"].isin(MEASURES)]
        wide = df.pivot_table(index="case", columns="measure", values="mean_steps_common").dropna()
        return {m: float(wide[m].mean()) for m in wide.columns}
    raise ValueError(f"no Table 7.7 comparison for task {task!r}")


def table7_7(comparisons: dict, path) -> pd.DataFrame:
    """``comparisons``: task -> its Fig. 7.1 / Table 7.5 / Table 7.6 CSV."""
    out = []
    for task in ("puddle", "acrobot", "scoring"):
        p = comparisons.get(task)
        line = {"task": task}
        if p is None or not Path(p).is_file():
            line.update(status=MISSING, missing=str(p))
            scores, verdict = {}, {}
        else:
            scores = measure_scores(task, p)
            verdict = verdicts(scores)
            line.update(status="ok", missing="")
        for k, m in enumerate(MEASURES):
            line[m] = verdict.get(m, "not compared" if line["status"] == "ok" else "")
            line[f"{m}_score"] = scores.get(m, np.nan)
            line[f"thesis_{m}"] = THESIS_TABLE7_7[task][k]
        line["score"] = {"puddle": "mean -J [steps] over common (N, N_c), Fig. 7.1",
                         "acrobot": "mean average time [s] over N_c, Table 7.5",
                         "scoring": "mean steps over the smallest-step and convergent maps, "
                                    "Table 7.6"}[task]
        line["rule"] = (f"lowest score better; within {EVEN_WITHIN:.0%} of the lowest even; "
                        "else worse")
        out.append(line)
    df = pd.DataFrame(out)
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def write_tables(sources: dict, outputs: dict) -> dict:
    """All five tables; ``sources`` has 'rows' (Tables 7.1-7.2), 'benchmarks' (7.3-7.4) and
    'comparisons' (7.7); ``outputs`` maps table7_1 ... table7_7 to paths."""
    rows = task_rows(sources.get("rows", {}))
    return {"table7_1": table7_1(rows, outputs["table7_1"]),
            "table7_2": table7_2(rows, outputs["table7_2"]),
            "table7_3": table7_3(sources.get("benchmarks", {}), outputs["table7_3"]),
            "table7_4": table7_4(sources.get("benchmarks", {}), outputs["table7_4"]),
            "table7_7": table7_7(sources.get("comparisons", {}), outputs["table7_7"])}
