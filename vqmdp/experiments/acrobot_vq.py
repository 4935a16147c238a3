"""Acrobot VQ maps (thesis Sec. 5.4): the (theta1, theta2) slices of the normal map clustered
by Lloyd, and each VQ map run from every start (Tables 5.5, 5.6)."""
from __future__ import annotations

import logging
import time

import numpy as np
import pandas as pd

from .. import fanout, store
from ..sim import acrobot as sim
from ..tasks import acrobot_grid as ag
from ..tasks.acrobot import TORQUES
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.vqmap import VQMap
from .acrobot import grid_from, load_mdp, load_policy

log = logging.getLogger(__name__)

THESIS_TABLE5_6 = {1: (93.3e3, 13.7), 2: (0.2e6, 13.7), 4: (0.3e6, 13.7), 8: (0.4e6, 13.2),
                   16: (0.8e6, 12.8), 32: (1.5e6, 12.3), 64: (3.0e6, 11.9), 128: (6.0e6, 11.6),
                   256: (12.0e6, 11.4)}
VALUE_FLOOR = -100.0       # s: d(s, a) = 0 where V < -100 s (Sec. 5.4.1)


def slice_blocking(grid: ag.AcrobotGrid) -> Blocking:
    """Eq. 5.9-5.10: one vector per (theta1, theta2) slice of (N_theta1/2 * N_theta2) vectors."""
    return Blocking((grid.n_theta1 // 2 * grid.n_theta2, grid.slice_size), (1, grid.slice_size))


def distortion_table(mdp: fanout.FanoutMDP, V, policy, grid: ag.AcrobotGrid) -> np.ndarray:
    """State-value distortion (Eq. 3.22) laid out per slice (N_nu, N_eps, M); zero where
    V < -100 s and at final states."""
    from ..vq.distortion import state_value_distortion_from_q

    Q = fanout.q_values(mdp, V)
    d = state_value_distortion_from_q(Q, policy, mdp.terminal, zero_where=V < VALUE_FLOOR)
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
             code: str = "") -> pd.DataFrame:
    """VQ maps of Sec. 5.4: the (theta1, theta2) slices clustered by Lloyd, one map per N_c."""
    mdp = load_mdp(mdp_path)
    grid, policy = load_policy(vi_path)
    V = store.read_array(vi_path, "V")
    t0 = time.perf_counter()
    table = distortion_table(mdp, V, policy.astype(np.int64), grid)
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
        __name__, kind="acrobot_vqmaps", task="acrobot", grid=grid.to_dict(),
        blocking=blocking.to_dict(), n_codewords=counts, distortion_s=distortion_s,
        summary=rows))
    return pd.DataFrame(rows)


def load_vqmaps(path) -> tuple[ag.AcrobotGrid, dict]:
    attrs = store.read_attrs(path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    maps = {c: VQMap(store.read_array(path, f"omega_{c}"), store.read_array(path, f"codebook_{c}"),
                     blocking, len(TORQUES)) for c in attrs["n_codewords"]}
    return grid_from(attrs["grid"]), maps


def evaluate_vqmaps(vq_path, table5_5_path, table5_6_path, max_time: float) -> pd.DataFrame:
    """Tables 5.5 (computation time per N_c) and 5.6 (each VQ map run from every start)."""
    attrs = store.read_attrs(vq_path)
    grid, maps = load_vqmaps(vq_path)
    rows = []
    for c, vq in maps.items():
        ev = sim.evaluate(grid, vq.to_policy(), max_time=max_time).summary()
        rows.append({"n_codewords": c, "size_bits": vq.size_bits, **ev,
                     "thesis_size_bits": THESIS_TABLE5_6.get(c, (np.nan,) * 2)[0],
                     "thesis_avg_time_s": THESIS_TABLE5_6.get(c, (np.nan,) * 2)[1]})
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
