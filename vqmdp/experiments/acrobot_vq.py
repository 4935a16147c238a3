"""Acrobot VQ maps (thesis Sec. 5.4): the (theta1, theta2) slices of the normal map clustered
by Lloyd, and each VQ map run from every start (Tables 5.5, 5.6)."""
from __future__ import annotations

import json
import logging
import time

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..mdp import fanout
from ..sim import acrobot as sim
from ..tasks import acrobot_grid as ag
from ..tasks.acrobot import TORQUES
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.vqmap import VQMap
from .acrobot import grid_from, load_mdp, load_policy

log = logging.getLogger(__name__)

# Table 5.6 of the thesis: size [bit], average and worst time [s]
THESIS_TABLE5_6 = {256: (23.9e6, 11.4, 45.6), 128: (11.9e6, 11.3, 60.4), 64: (5.98e6, 11.8, 51.6),
                   32: (2.99e6, 12.4, 63.5), 16: (1.50e6, 12.8, 78.7), 8: (748e3, 13.4, 55.5),
                   4: (375e3, 13.7, 71.3), 2: (187e3, 13.7, 62.1), 1: (93.3e3, 13.7, 85.0)}
VALUE_FLOOR = -100.0       # s: d(s, a) = 0 where V < -100 s (Sec. 5.4.1)


def slice_blocking(grid: ag.AcrobotGrid) -> Blocking:
    """Eq. 5.9-5.10: one vector per (theta1, theta2) slice of (N_theta1/2 * N_theta2) vectors."""
    return Blocking((grid.n_theta1 // 2 * grid.n_theta2, grid.slice_size), (1, grid.slice_size))


MEASURES = ("state_value", "difference_count", "control_input")


def distortion_table(mdp: fanout.FanoutMDP, V, policy, grid: ag.AcrobotGrid,
                     measure: str = "state_value") -> np.ndarray:
    """d(s, tau) laid out per slice (N_nu, N_eps, M), zero where V < -100 s and at final
    states: the state-value distortion (Eq. 3.22), the difference count (Eq. 7.5) or the
    control-input distortion |pi(s) - tau| in N m (Eq. 7.6)."""
    from ..vq import distortion as vqd

    low = V < VALUE_FLOOR
    if measure == "state_value":
        d = vqd.state_value_distortion_from_q(fanout.q_values(mdp, V), policy, mdp.terminal,
                                              zero_where=low)
    elif measure == "difference_count":
        d = vqd.difference_count_distortion(policy, len(TORQUES), mdp.terminal)
    elif measure == "control_input":
        d = vqd.control_input_distortion(policy, np.asarray(TORQUES)[:, None], mdp.terminal)
    else:
        raise ValueError(f"distortion measure must be one of {MEASURES}, got {measure!r}")
    d[low] = 0.0
    return d.reshape(grid.n_theta1 // 2 * grid.n_theta2, grid.slice_size, len(TORQUES))


def doubling_codebooks(table, n_codewords, lloyd_max_iterations: int):
    """Lloyd (Fig. 3.9) for each N_c, ascending, each started from the previous result
    repeated (LBG-style doubling); the repeated codewords start empty, and Lloyd's empty-
    cluster rule gives each the vector that gains most by its own codeword, a greedy split.

    The thesis does not say how its Lloyd runs were started (Sec. 5.4.1). The exact PNN used
    for the puddle maps needs hours on 648 vectors of 46,656 elements, so it is not used here.
    N_c = 1 starts from any codeword: one Lloyd step gives the best single vector (Eq. 3.26)."""
    out, prev = {}, table[:1].argmin(axis=2)
    for c in sorted(int(c) for c in n_codewords):
        init = np.concatenate([prev] * (-(-c // len(prev))))[:c]
        t0 = time.perf_counter()
        res = lloyd(table, init, max_iterations=lloyd_max_iterations)
        out[c] = (res, time.perf_counter() - t0)
        prev = res.clustering.codebook
    return out


def compress(mdp_path, vi_path, path, n_codewords, lloyd_max_iterations: int,
             code: str = "", measure: str = "state_value") -> pd.DataFrame:
    """VQ maps of Sec. 5.4 (and 7.2.3): the (theta1, theta2) slices clustered by Lloyd under
    one distortion measure, one map per N_c."""
    mdp = load_mdp(mdp_path)
    grid, policy = load_policy(vi_path)
    V = store.read_array(vi_path, "V")
    t0 = time.perf_counter()
    table = distortion_table(mdp, V, policy.astype(np.int64), grid, measure)
    del mdp
    distortion_s = time.perf_counter() - t0
    blocking = slice_blocking(grid)
    counts = sorted(int(c) for c in n_codewords if int(c) <= blocking.n_vectors)
    arrays, rows = {}, []
    for c, (res, seconds) in doubling_codebooks(table, counts, lloyd_max_iterations).items():
        vq = VQMap.from_clustering(res.clustering, blocking, len(TORQUES))
        arrays[f"omega_{c}"] = vq.omega.astype(np.uint16)
        arrays[f"codebook_{c}"] = vq.codebook.astype(np.int8)
        rows.append({"n_codewords": c, "size_bits": vq.size_bits,
                     "lloyd_iterations": res.iterations, "lloyd_s": seconds,
                     "lloyd_distortion": float(res.clustering.total)})
        log.info("N_c=%d: %d bit, %d Lloyd iterations, %.1f s", c, vq.size_bits, res.iterations,
                 seconds)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="acrobot_vqmaps", task="acrobot", grid=grid.to_dict(), measure=measure,
        blocking=blocking.to_dict(), n_codewords=counts, distortion_s=distortion_s,
        summary=rows))
    return pd.DataFrame(rows)


def load_vqmaps(path) -> tuple[ag.AcrobotGrid, dict]:
    attrs = store.read_attrs(path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    maps = {c: VQMap(store.read_array(path, f"omega_{c}"), store.read_array(path, f"codebook_{c}"),
                     blocking, len(TORQUES)) for c in attrs["n_codewords"]}
    return grid_from(attrs["grid"]), maps


def evaluate_vqmaps(vq_path, table5_5_path, table5_6_path, max_time: float,
                    params=None) -> pd.DataFrame:
    """Tables 5.5 (computation time per N_c) and 5.6 (each VQ map run from every start)."""
    attrs = store.read_attrs(vq_path)
    grid, maps = load_vqmaps(vq_path)
    rows = []
    for c, vq in maps.items():
        ev = sim.evaluate(grid, vq.to_policy(), max_time=max_time, params=params).summary()
        rows.append({"n_codewords": c, "size_bits": vq.size_bits, **ev,
                     **dict(zip(("thesis_size_bits", "thesis_avg_time_s", "thesis_worst_time_s"),
                                THESIS_TABLE5_6.get(c, (np.nan,) * 3)))})
        log.info("N_c=%d: %d / %d succeed, avg %.2f s", c, ev["successes"], ev["trials"],
                 ev["avg_time_s"])
    df = pd.DataFrame(rows)
    df.to_csv(table5_6_path, index=False, float_format="%.6g")
    times = pd.DataFrame(attrs["summary"])[["n_codewords", "lloyd_s", "lloyd_iterations"]]
    times = pd.concat([times, pd.DataFrame([{"n_codewords": "all d(s, a)",
                                             "lloyd_s": attrs["distortion_s"]}])])
    times.rename(columns={"lloyd_s": "time_s"}).to_csv(table5_5_path, index=False,
                                                     float_format="%.4g")
    return df


# Table 7.5 of the thesis: average and worst time [s] per N_c and measure
THESIS_TABLE7_5 = {
    256: (11.4, 12.4, 12.4, 45.6, 48.7, 60.3), 128: (11.3, 12.3, 12.4, 60.4, 42.2, 52.3),
    64: (11.8, 11.9, 12.2, 51.6, 51.9, 56.3), 32: (12.4, 12.4, 12.9, 63.5, 59.5, 59.2),
    16: (12.8, 13.0, 13.8, 78.7, 56.6, 57.5), 8: (13.4, 13.5, 14.3, 55.5, 59.8, 61.8),
    4: (13.7, 13.6, 15.1, 71.3, 54.5, 106.2), 2: (13.7, 14.0, 16.0, 62.1, 75.3, 117.6),
    1: (13.7, 14.1, 17.9, 85.0, 59.7, np.nan)}


def table7_5(evaluation_csvs: dict, path) -> pd.DataFrame:
    """Average and worst time of the VQ maps of each measure (Table 7.5), the thesis's beside."""
    parts = []
    for measure, p in evaluation_csvs.items():
        df = pd.read_csv(p)[["n_codewords", "avg_time_s", "worst_time_s", "successes", "trials"]]
        parts.append(df.set_index("n_codewords").add_prefix(f"{measure}_"))
    out = pd.concat(parts, axis=1).sort_index(ascending=False).reset_index()
    for k, m in enumerate(MEASURES):
        out[f"thesis_{m}_avg_time_s"] = [THESIS_TABLE7_5.get(c, (np.nan,) * 6)[k]
                                         for c in out["n_codewords"]]
        out[f"thesis_{m}_worst_time_s"] = [THESIS_TABLE7_5.get(c, (np.nan,) * 6)[3 + k]
                                           for c in out["n_codewords"]]
    out.to_csv(path, index=False, float_format="%.6g")
    return out


# App. A.3: the maps run on an Acrobot whose parameters differ from those they were made for
PARAMETER_ERRORS = {"tableA_1": {"m1": 1.1}, "tableA_2": {"m2": 1.1},
                    "tableA_3": {"l1": 0.9, "l2": 1.1}}


def robustness(vi_path, vq_path, nominal_maps_csv, nominal_vq_csv, path, change: dict,
               max_time: float) -> pd.DataFrame:
    """Table A.1-A.3: average and worst time of the normal map, its VQ maps and the minimum
    map under changed parameters, and the loss against the nominal run."""
    from dataclasses import replace

    from ..tasks.acrobot import AcrobotParams

    params = replace(AcrobotParams(), **change)
    grid, policy = load_policy(vi_path)
    _, maps = load_vqmaps(vq_path)
    nominal_maps = pd.read_csv(nominal_maps_csv).set_index("map")
    nominal_vq = pd.read_csv(nominal_vq_csv).set_index("n_codewords")
    rows = []
    runs = [("normal", policy, nominal_maps.loc["normal"])]
    runs += [(str(c), maps[c].to_policy(), nominal_vq.loc[c]) for c in sorted(maps, reverse=True)]
    runs += [("minimum map", "minimum", nominal_maps.loc["minimum"])]
    for name, pol, nominal in runs:
        ev = sim.evaluate(grid, pol, max_time=max_time, params=params).summary()
        rows.append({"map": name, **{k: ev[k] for k in ("avg_time_s", "worst_time_s", "trials",
                                                         "successes", "failures", "unfinished")},
                     "avg_loss_s": ev["avg_time_s"] - nominal["avg_time_s"],
                     "worst_loss_s": ev["worst_time_s"] - nominal["worst_time_s"],
                     "parameters": json.dumps(change)})
        log.info("%s under %s: %d / %d succeed, avg %.2f s", name, change, ev["successes"],
                 ev["trials"], ev["avg_time_s"])
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df
