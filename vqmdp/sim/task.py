"""A user task's maps run in its own continuous model: episodes stepped by the task's step
function or simulator (``Task.transition``), read through the map at every point.

Starts come from ``task.start(rng, n)``, else uniformly from the grid's non-final points.
An episode ends when the step reports done or a final point is reached (its final value is
earned), or after ``task.max_steps`` steps. Success is ``task.success(return, steps,
ended)`` where given, else ending before the step limit.
"""
from __future__ import annotations

import numpy as np
from ..lazy import pandas as pd

from ..tasks.task import MapPolicy


def starts(task, rng, n: int) -> np.ndarray:
    if task.start is not None:
        return np.asarray(task.start(rng, n), dtype=np.float64).reshape(n, task.grid.ndim)
    lo = np.array([a.low for a in task.grid.axes])
    hi = np.array([a.high for a in task.grid.axes])
    out = np.empty((0, task.grid.ndim))
    while out.shape[0] < n:
        x = rng.uniform(lo, hi, size=(2 * n, task.grid.ndim))
        out = np.concatenate([out, x[~task.is_final(x)]])
    return out[:n]


def run_episodes(task, policy, episodes: int, seed: int) -> pd.DataFrame:
    """One row per episode: return, steps, terminated (ended), success."""
    rng = np.random.default_rng(seed)
    x = starts(task, rng, int(episodes))
    n = x.shape[0]
    ret, steps = np.zeros(n), np.zeros(n, dtype=np.int64)
    ended, live = np.zeros(n, bool), np.ones(n, bool)
    for _ in range(int(task.max_steps)):
        idx = np.flatnonzero(live)
        if not idx.size:
            break
        a = rng.integers(task.n_actions, size=idx.size) if policy is None else policy(x[idx])
        for act in np.unique(a):
            sel = idx[a == act]
            nxt, r, done, value = task.transition(x[sel], int(act), rng)
            ret[sel] += r + value
            steps[sel] += 1
            x[sel] = nxt
            ended[sel] |= done
            live[sel] &= ~done
    ok = (task.success(ret, steps, ended) if task.success is not None else ended)
    return pd.DataFrame({"episode": np.arange(n), "return": ret, "steps": steps,
                         "terminated": ended, "success": np.asarray(ok, bool)})


def summarise(df: pd.DataFrame) -> dict:
    r = df["return"].to_numpy()
    return {"episodes": int(len(df)), "mean_return": float(r.mean()),
            "return_stderr": float(r.std(ddof=1) / np.sqrt(len(r))) if len(r) > 1 else 0.0,
            "min_return": float(r.min()), "success_rate": float(df["success"].mean()),
            "mean_steps": float(df["steps"].mean())}


def evaluate_map(task, policy, episodes: int, seed: int) -> dict:
    return summarise(run_episodes(task, MapPolicy(task, policy), episodes, seed))


def evaluate_random(task, episodes: int, seed: int) -> dict:
    return summarise(run_episodes(task, None, episodes, seed))
