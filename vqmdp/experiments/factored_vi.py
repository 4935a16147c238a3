"""Value iteration of a factored MDP (``mdp.factored``), store to store, checkpointed beside
its output: the going-to-ball map (Sec. 6.2), the 5-D scoring map (Sec. 6.4.9) and the
goalkeeper's (App. C)."""
from __future__ import annotations

import logging
import time

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import ResumableSweeps, fingerprint
from ..mdp import factored as fm
from ..samap import StateActionMap

log = logging.getLogger(__name__)


def factored_value_iterate(op: fm.FactoredMDP, path, fingerprint: str, initial: str,
                           max_sweeps: int, checkpoint_every_seconds: float = 30.0,
                           attrs: dict | None = None, extra_arrays=None, delta_masks=None):
    """Sweeps to Delta = 0 from ``initial`` values, resumed from the checkpoint beside
    ``path`` when its ``fingerprint`` matches; stores costs, the greedy policy (int8), Delta
    and time per sweep, ``attrs``, and the arrays ``extra_arrays(Q, policy)`` returns.
    ``delta_masks`` {name: (N,) bool}: Delta over those states alone, per sweep, stored as
    ``deltas_{name}``. Returns the result."""
    sweeps = ResumableSweeps(path, fingerprint, every_seconds=checkpoint_every_seconds,
                             logger=log)
    masks = {k: np.asarray(m, dtype=bool) for k, m in (delta_masks or {}).items()}
    C0, deltas0, seconds0 = None, [], []
    part0 = {k: [] for k in masks}
    if sweeps.saved is not None:
        C0, deltas0 = sweeps.saved["costs"], list(sweeps.saved["deltas"])
        seconds0, op.hint[:] = list(sweeps.saved["seconds"]), sweeps.saved["hint"]
        part0 = {k: list(sweeps.saved[f"deltas_{k}"]) for k in masks}
    start = fm.initial_costs(op, initial) if C0 is None else C0
    sweeps.start(start, len(deltas0))
    previous = np.array(start, dtype=np.int32)
    part = {k: [] for k in masks}

    def progress(n, C, deltas, seconds):
        if masks:
            change = np.abs(C.astype(np.int32) - previous)
            for k, m in masks.items():
                part[k].append(float(change[m].max(initial=0)) * fm.COST_UNIT)
            previous[:] = C
        sweeps.record(len(deltas0) + n, deltas[-1], C,
                      lambda: {"costs": C, "hint": op.hint,
                               "deltas": np.array(deltas0 + list(deltas)),
                               "seconds": np.array(seconds0 + list(seconds)),
                               **{f"deltas_{k}": np.array(part0[k] + part[k]) for k in masks}})

    res = fm.value_iteration(op, initial, max_sweeps - len(deltas0), C0=C0, callback=progress)
    if not res.converged:
        raise RuntimeError(f"values still change after {max_sweeps} sweeps")
    t0 = time.perf_counter()
    Q = fm.q_costs(op, res.costs)
    policy = fm.greedy(Q, op.terminal)
    extra = {} if extra_arrays is None else extra_arrays(Q, policy)
    deltas = np.concatenate([deltas0, res.deltas])
    seconds = np.concatenate([seconds0, res.seconds])
    parts = {f"deltas_{k}": np.array(part0[k] + part[k]) for k in masks}
    store.write_store(path, {"costs": res.costs, "policy": policy.astype(np.int8),
                             "deltas": deltas, "seconds": seconds, **parts, **extra},
                      store.provenance(__name__, kind="value_iteration", initial=initial,
                                       sweeps=int(deltas.size), total_seconds=float(seconds.sum()),
                                       greedy_seconds=round(time.perf_counter() - t0, 3),
                                       saturated=int((res.costs == fm.SATURATED).sum()),
                                       size_bits=StateActionMap(policy, op.n_actions).size_bits,
                                       **(attrs or {})))
    sweeps.finish()
    return res


def value_iterate_tables(op: fm.FactoredMDP, tables_path, path, initial: str, max_sweeps: int,
                         checkpoint_every_seconds: float, code: str, attrs: dict,
                         delta_masks=None):
    """``factored_value_iterate`` of the operator read from the tables store ``tables_path``,
    fingerprinted by that store's attributes, ``initial``, ``attrs`` and the ``code`` hash."""
    return factored_value_iterate(op, path, fingerprint(tables=store.read_attrs(tables_path),
                                                        initial=initial, code=code,
                                                        attrs=attrs),
                                  initial, max_sweeps, checkpoint_every_seconds, attrs=attrs,
                                  delta_masks=delta_masks)


def sweep_tables(vi_path, csv_path, times_path) -> pd.DataFrame:
    """Delta per sweep, and over each ``delta_masks`` subset (``csv_path``, the same on every
    run), and the wall-clock time of each sweep (``times_path``, which differs from run to run and machine to machine)."""
    arrays, _ = store.read_store(vi_path)
    deltas, seconds = arrays["deltas"], arrays["seconds"]
    sweep = np.arange(1, deltas.size + 1)
    df = pd.DataFrame({"sweep": sweep, "delta_steps": deltas,
                       **{f"delta_{k.removeprefix('deltas_')}_steps": v
                          for k, v in sorted(arrays.items()) if k.startswith("deltas_")}})
    df.to_csv(csv_path, index=False, float_format="%.6g")
    pd.DataFrame({"sweep": sweep, "seconds": seconds, "elapsed_s": np.cumsum(seconds)}).to_csv(
        times_path, index=False, float_format="%.6g")
    return df
