"""Maps run back in Gymnasium: seeded episodes of the real environment (``gymnasium.make``,
time limit and all), many at once in lock step so the map is read for a whole batch.

Episode k is reset with seed ``seed + k``, as a single environment reset that way would be,
so results do not depend on the batch size. A random policy draws its actions from
``numpy.random.default_rng(seed)``.
"""
from __future__ import annotations

import numpy as np
from ..lazy import pandas as pd

from ..tasks import gym as tg
from ..tasks.task import MapPolicy
from .task import summarise


def run_episodes(env_id: str, policy, episodes: int = 1000, seed: int = 0, batch: int = 250,
                 rng=None) -> pd.DataFrame:
    """One row per episode: return, steps, terminated, truncated, success.

    ``policy``: a ``MapPolicy`` (states -> action indices, batched), or None for uniformly
    random actions."""
    s = tg.spec(env_id)
    rows = []
    rng = np.random.default_rng(seed) if rng is None else rng
    for first in range(0, int(episodes), int(batch)):
        envs = [tg.make_env(env_id) for _ in range(min(batch, episodes - first))]
        actions = tg.env_actions(s, envs[0])
        obs = np.stack([e.reset(seed=seed + first + k)[0] for k, e in enumerate(envs)])
        n = len(envs)
        ret, steps = np.zeros(n), np.zeros(n, dtype=np.int64)
        term, trunc = np.zeros(n, bool), np.zeros(n, bool)
        live = np.ones(n, bool)
        last = s.obs_to_state(obs)
        while live.any():
            idx = np.flatnonzero(live)
            states = s.obs_to_state(obs[idx])
            a = (rng.integers(len(actions), size=idx.size) if policy is None
                 else policy(states))
            for j, i in enumerate(idx):
                o, r, te, tr, _ = envs[i].step(tg.env_action(s, actions, int(a[j])))
                obs[i] = o
                ret[i] += r
                steps[i] += 1
                if te or tr:
                    live[i] = False
                    term[i], trunc[i] = te, tr
                    last[i] = s.obs_to_state(o)
        for e in envs:
            e.close()
        if s.success == "terminated":
            ok = term
        elif s.success == "survived":
            ok = ~term
        else:                                   # upright: ends within 0.2 rad of the top
            ok = np.abs(last[:, 0]) < 0.2
        for k in range(n):
            rows.append({"episode": first + k, "return": ret[k], "steps": int(steps[k]),
                         "terminated": bool(term[k]), "truncated": bool(trunc[k]),
                         "success": bool(ok[k])})
    return pd.DataFrame(rows)


def evaluate_map(task, policy, episodes: int, seed: int) -> dict:
    """A stored map (policy array, VQ map or DLVQ table) of a Gymnasium task, summarised."""
    return summarise(run_episodes(task.info["gym"], MapPolicy(task, policy), episodes, seed))


def evaluate_random(env_id: str, episodes: int, seed: int) -> dict:
    return summarise(run_episodes(env_id, None, episodes, seed))


def threshold(env_id: str):
    """Gymnasium's solved threshold (``spec.reward_threshold``), None where it gives none."""
    env = tg.make_env(env_id)
    t = env.spec.reward_threshold
    env.close()
    return None if t is None else float(t)
