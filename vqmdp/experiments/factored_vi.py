"""Value iteration of a factored MDP (``mdp.factored``), store to store, checkpointed beside
its output: the going-to-ball map (Sec. 6.2), the 5-D scoring map (Sec. 6.4.9) and the
goalkeeper's (App. C)."""
from __future__ import annotations

import logging
import time

import numpy as np
import pandas as pd

from .. import store
from ..checkpoint import ResumableSweeps, fingerprint
from ..mdp import factored as fm
from ..samap import StateActionMap

log = logging.getLogger(__name__)


def factored_value_iterate(op: fm.FactoredMDP, path, fingerprint: str, initial: str,
                           max_sweeps: int, checkpoint_every_seconds: float = 30.0,
                           attrs: dict | None = None, extra_arrays=None):
    """Sweeps to Delta = 0 from ``initial`` values, resumed from the checkpoint beside
    ``path`` when its ``fingerprint`` matches; stores costs, the greedy policy (int8), Delta
    and time per sweep, ``attrs``, and the arrays ``extra_arrays(Q, policy)`` returns.
    Returns the result."""
    sweeps = ResumableSweeps(path, fingerprint, every_seconds=checkpoint_every_seconds,
                             logger=log)
    C0, deltas0, seconds0 = None, [], []
    if sweeps.saved is not None:
        C0, deltas0 = sweeps.saved["costs"], list(sweeps.saved["deltas"])
        seconds0, op.hint[:] = list(sweeps.saved["seconds"]), sweeps.saved["hint"]
    sweeps.start(fm.initial_costs(op, initial) if C0 is None else C0, len(deltas0))

    def progress(n, C, deltas, seconds):
        sweeps.record(len(deltas0) + n, deltas[-1], C,
                      lambda: {"costs": C, "hint": op.hint,
                               "deltas": np.array(deltas0 + list(deltas)),
                               "seconds": np.array(seconds0 + list(seconds))})

    res = fm.value_iteration(op, initial, max_sweeps - len(deltas0), C0=C0, callback=progress)
    if not res.converged:
        raise RuntimeError(f"values still change after {max_sweeps} sweeps")
    t0 = time.perf_counter()
    Q = fm.q_costs(op, res.costs)
    policy = fm.greedy(Q, op.terminal)
    extra = {} if extra_arrays is None else extra_arrays(Q, policy)
    deltas = np.concatenate([deltas0, res.deltas])
    seconds = np.concatenate([seconds0, res.seconds])
    store.write_store(path, {"costs": res.costs, "policy": policy.astype(np.int8),
                             "deltas": deltas, "seconds": seconds, **extra},
                      store.provenance(__name__, kind="value_iteration", initial=initial,
                                       sweeps=int(deltas.size), total_seconds=float(seconds.sum()),
                                       greedy_seconds=round(time.perf_counter() - t0, 3),
                                       saturated=int((res.costs == fm.SATURATED).sum()),
                                       size_bits=StateActionMap(policy, op.n_actions).size_bits,
                                       **(attrs or {})))
    sweeps.finish()
    return res


def value_iterate_tables(op: fm.FactoredMDP, tables_path, path, initial: str, max_sweeps: int,
                         checkpoint_every_seconds: float, code: str, attrs: dict):
    """``factored_value_iterate`` of the operator read from the tables store ``tables_path``,
    fingerprinted by that store's attributes, ``initial`` and the ``code`` hash."""
    return factored_value_iterate(op, path, fingerprint(tables=store.read_attrs(tables_path),
                                                        initial=initial, code=code),
                                  initial, max_sweeps, checkpoint_every_seconds, attrs=attrs)


def sweep_tables(vi_path, csv_path, times_path) -> pd.DataFrame:
    """Delta per sweep (``csv_path``, the same on every run) and the wall-clock time of each
    sweep (``times_path``, which differs from run to run and machine to machine)."""
    deltas = store.read_array(vi_path, "deltas")
    seconds = store.read_array(vi_path, "seconds")
    sweep = np.arange(1, deltas.size + 1)
    df = pd.DataFrame({"sweep": sweep, "delta_steps": deltas})
    df.to_csv(csv_path, index=False, float_format="%.6g")
    pd.DataFrame({"sweep": sweep, "seconds": seconds, "elapsed_s": np.cumsum(seconds)}).to_csv(
        times_path, index=False, float_format="%.6g")
    return df
