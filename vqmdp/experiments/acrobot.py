"""Acrobot height task (thesis ch. 5), store to store: transitions, value iteration and the
evaluation of each map (Table 5.4). The VQ maps are in ``acrobot_vq``."""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import ChunkedBuild, ResumableSweeps, fingerprint
from ..mdp import fanout
from ..mdp.base import initial_values
from ..samap import StateActionMap
from ..sim import acrobot as sim
from ..tasks import acrobot_grid as ag
from ..tasks.acrobot import TORQUES

log = logging.getLogger(__name__)

# Table 5.4 and 5.6 of the thesis: size [bit], average and worst time [s]
THESIS_TABLE5_4 = {"dense_c": (484e6, 8.8, 36.1), "dense_b": (242e6, 9.4, 31.1),
                   "dense_a": (121e6, 10.2, 34.1), "normal": (60.5e6, 11.3, 39.6),
                   "coarse_a": (30.2e6, 14.2, 55.3), "coarse_b": (15.1e6, 18.0, np.nan),
                   "minimum": (2, 17.0, np.nan)}


def grid_from(spec) -> ag.AcrobotGrid:
    """A named grid of Sec. 5.3.4 or a dict of interval counts."""
    if isinstance(spec, str):
        if spec not in ag.GRIDS:
            raise ValueError(f"unknown Acrobot map {spec!r}; known: {sorted(ag.GRIDS)}")
        return ag.GRIDS[spec]
    keys = ("n_theta1", "n_theta2", "n_dtheta1", "n_dtheta2", "final_rule")
    return ag.AcrobotGrid(**{k: spec[k] for k in keys if k in spec})


def transitions(grid: ag.AcrobotGrid, path, substeps: int = 1, code: str = "") -> None:
    """Successors of every stored state, one (theta1) slab a block, resumable."""
    terminal = ag.terminal_mask(grid)
    rows = grid.n_theta2 * grid.slice_size
    build = ChunkedBuild(path, fingerprint(grid=grid.to_dict(), substeps=substeps, code=code),
                         "succ", (grid.n_states, len(TORQUES), 4), rows, dtype="int32")
    t0 = time.perf_counter()
    for k in build.pending():
        sl = build.rows_of(k)
        build.write(k, ag.successors(grid, sl.start, sl.stop - sl.start, terminal,
                                     substeps=substeps))
        log.info("slab %d of %d: %.1f s", k + 1, build.n_blocks, time.perf_counter() - t0)
    build.finish(store.provenance(__name__, kind="acrobot_transitions", task="acrobot",
                                  grid=grid.to_dict(), substeps=substeps,
                                  n_states=grid.n_states, seconds=time.perf_counter() - t0))
    # the final states beside the successors (small; written into the finished store)
    import zarr

    group = zarr.open_group(zarr.storage.LocalStore(str(path)), mode="r+")
    group.create_array("terminal", data=terminal, compressors=store.compressors())


def load_mdp(path) -> fanout.FanoutMDP:
    succ = store.read_array(path, "succ")
    terminal = store.read_array(path, "terminal")
    return fanout.FanoutMDP(succ, np.full(len(TORQUES), ag.STEP_REWARD), terminal, 0.0,
                            ag.FAILURE_VALUE)


def value_iterate(mdp_path, path, theta: float, max_sweeps: int,
                  checkpoint_every_seconds: float = 60.0, code: str = ""):
    """Fig. 2.5 to the thesis's 1e-5, checkpointed beside ``path``, one log line a sweep."""
    mdp = load_mdp(mdp_path)
    attrs = store.read_attrs(mdp_path)
    sweeps = ResumableSweeps(path, fingerprint(mdp=attrs, theta=theta, code=code),
                             every_seconds=checkpoint_every_seconds, logger=log)
    V0, residuals0 = (None, None) if sweeps.saved is None else (sweeps.saved["V"],
                                                                sweeps.saved["residuals"])
    sweeps.start(initial_values(mdp, V0, check_finite=False),
                 0 if residuals0 is None else len(residuals0))

    def progress(sweep, V, residuals):
        sweeps.record(sweep, residuals[-1], V,
                      lambda: {"V": V, "residuals": np.asarray(residuals)})

    res = fanout.value_iteration(mdp, theta=theta, max_sweeps=max_sweeps, V0=V0,
                                 residuals0=residuals0, tie_order=ag.TIE_ORDER, callback=progress)
    if not res.converged:
        raise RuntimeError(f"value iteration did not reach theta={theta} in {max_sweeps} sweeps")
    samap = StateActionMap(res.policy, len(TORQUES))
    store.write_store(path, {"V": res.V, "policy": res.policy.astype(np.int8),
                             "residuals": res.residuals},
                      store.provenance(__name__, kind="value_iteration", task="acrobot",
                                       grid=attrs["grid"], theta=theta, sweeps=res.sweeps,
                                       seconds=round(res.seconds, 3), size_bits=samap.size_bits,
                                       tie_order=list(ag.TIE_ORDER)))
    sweeps.finish()
    return res


def load_policy(vi_path):
    attrs = store.read_attrs(vi_path)
    return grid_from(attrs["grid"]), store.read_array(vi_path, "policy")


def evaluate(vi_path, path, max_time: float, name: str = "") -> dict:
    """Table 5.4's row of one map: every start of Sec. 5.3.4 run in continuous time.
    ``vi_path=None`` with name 'minimum' runs the 2-bit rule of Eq. 5.8."""
    if vi_path is None:
        grid, policy, size = ag.GRIDS["normal"], "minimum", 2
    else:
        grid, policy = load_policy(vi_path)
        size = StateActionMap(policy.astype(np.int64), len(TORQUES)).size_bits
    # no wall-clock time in the result (the job's benchmark has it), so reruns write the same
    ev = sim.evaluate(grid, policy, max_time=max_time)
    out = {"map": name, **grid.to_dict(), "size_bits": size, **ev.summary(),
           "max_time_s": max_time}
    Path(path).write_text(json.dumps(out, indent=1))
    log.info("%s: %d / %d succeed, avg %.2f s, worst %.2f s", name, out["successes"],
             out["trials"], out["avg_time_s"], out["worst_time_s"])
    return out


def table5_4(evaluation_paths, path) -> pd.DataFrame:
    rows = [json.loads(Path(p).read_text()) for p in evaluation_paths]
    df = pd.DataFrame(rows)[["map", "size_bits", "avg_time_s", "worst_time_s", "trials",
                             "successes", "failures", "unfinished"]]
    for k, col in enumerate(("thesis_size_bits", "thesis_avg_time_s", "thesis_worst_time_s")):
        df[col] = [THESIS_TABLE5_4.get(m, (np.nan,) * 3)[k] for m in df["map"]]
    df = df.sort_values("size_bits", ascending=False)
    df.to_csv(path, index=False, float_format="%.6g")
    return df
