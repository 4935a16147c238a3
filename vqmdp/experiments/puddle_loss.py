"""Why compression breaks maps (thesis Sec. 4.1.1, Fig. 4.1-4.3): the value lost over the whole
map when one or two actions change.

Values are exact policy evaluation (a sparse linear solve); a state from which the changed map
may never reach the goal has value -inf, and its loss is infinite.

- Fig. 4.1: one configured change on a fine map.
- Fig. 4.2, the serious case: of every single change of every non-final state, the one that
  strands the most states (infinite loss), ties broken by the finite loss.
- Fig. 4.3, the synergic case: of every pair of neighbouring states turned to point at each
  other, the one whose joint loss most exceeds the sum of the two single losses (both finite).
"""
from __future__ import annotations

import numpy as np
from ..lazy import pandas as pd

from .. import dp
from ..mdp.stored import load_mdp
from ..tasks import puddle
from .puddle import load_solution

ACTION_INDEX = {name: k for k, name in enumerate(puddle.ACTIONS)}


def map_values(mdp, policy) -> np.ndarray:
    return dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V


def value_loss(mdp, policy, V, changes) -> tuple[np.ndarray, np.ndarray]:
    """The changed map and V - V_changed (inf where the changed map may never reach the goal)."""
    changed = np.array(policy, copy=True)
    for s, a in changes:
        changed[s] = a
    V_changed = map_values(mdp, changed)
    with np.errstate(invalid="ignore"):
        loss = np.where(np.isfinite(V_changed), V - V_changed, np.inf)
    return changed, loss


def _summary(loss):
    finite = np.isfinite(loss)
    return {"stranded_states": int((~finite).sum()), "finite_loss": float(loss[finite].sum())}


def _describe(n, s, old, new):
    iy, ix = divmod(int(s), n)
    return {"state": int(s), "x": (ix + 0.5) / n, "y": (iy + 0.5) / n,
            "from": puddle.ACTIONS[old], "to": puddle.ACTIONS[new]}


def _load(mdp_path, vi_path):
    mdp = load_mdp(mdp_path)
    mdp = mdp.to_sparse() if hasattr(mdp, "to_sparse") else mdp
    n, _, policy, _ = load_solution(vi_path)
    V = map_values(mdp, policy)
    return mdp, n, policy, V


def one_change(mdp_path, vi_path, x: float, y: float, action: str) -> dict:
    """Fig. 4.1: the map with the action of the cell holding (x, y) set to ``action``."""
    mdp, n, policy, V = _load(mdp_path, vi_path)
    s = min(int(y * n), n - 1) * n + min(int(x * n), n - 1)
    a = ACTION_INDEX[action]
    changed, loss = value_loss(mdp, policy, V, [(s, a)])
    return {"n": n, "terminal": mdp.terminal, "policy": policy, "maps": [changed],
            "losses": [loss], "changes": [[_describe(n, s, policy[s], a)]]}


def most_serious_change(mdp_path, vi_path) -> dict:
    """Fig. 4.2: the single change that strands the most states, then loses the most value."""
    mdp, n, policy, V = _load(mdp_path, vi_path)
    best, best_key = None, None
    for s in np.flatnonzero(~np.asarray(mdp.terminal, bool)):
        for a in range(mdp.n_actions):
            if a == policy[s]:
                continue
            _, loss = value_loss(mdp, policy, V, [(s, a)])
            k = _summary(loss)
            key = (k["stranded_states"], k["finite_loss"])
            if best_key is None or key > best_key:
                best, best_key = (s, a, loss), key
    s, a, loss = best
    changed = np.array(policy, copy=True)
    changed[s] = a
    return {"n": n, "terminal": mdp.terminal, "policy": policy, "maps": [changed],
            "losses": [loss], "changes": [[_describe(n, s, policy[s], a)]]}


def synergic_pair(mdp_path, vi_path) -> dict:
    """Fig. 4.3: two neighbours made to face each other, alone and together."""
    mdp, n, policy, V = _load(mdp_path, vi_path)
    terminal = np.asarray(mdp.terminal, bool)
    single = {}

    def loss_of(changes):
        key = tuple(changes)
        if len(changes) == 1 and key in single:
            return single[key]
        out = value_loss(mdp, policy, V, changes)[1]
        if len(changes) == 1:
            single[key] = out
        return out

    best, best_gain = None, -np.inf
    for s in range(n * n):
        iy, ix = divmod(s, n)
        for toward, back, (dx, dy) in (("right", "left", (1, 0)), ("up", "down", (0, 1))):
            jx, jy = ix + dx, iy + dy
            if jx >= n or jy >= n:
                continue
            t = jy * n + jx
            if terminal[s] or terminal[t]:
                continue
            c1, c2 = (s, ACTION_INDEX[toward]), (t, ACTION_INDEX[back])
            if policy[s] == c1[1] or policy[t] == c2[1]:
                continue              # one of the two would be no change
            l1, l2 = loss_of([c1]), loss_of([c2])
            if not (np.isfinite(l1).all() and np.isfinite(l2).all()):
                continue
            both = loss_of([c1, c2])
            stranded = int((~np.isfinite(both)).sum())
            gain = (stranded, float(both[np.isfinite(both)].sum() - l1.sum() - l2.sum()))
            if best is None or gain > best_gain:
                best, best_gain = (c1, c2, l1, l2, both), gain
    c1, c2, l1, l2, both = best
    maps = []
    for changes in ([c1], [c2], [c1, c2]):
        m = np.array(policy, copy=True)
        for s, a in changes:
            m[s] = a
        maps.append(m)
    d1, d2 = _describe(n, c1[0], policy[c1[0]], c1[1]), _describe(n, c2[0], policy[c2[0]], c2[1])
    return {"n": n, "terminal": mdp.terminal, "policy": policy, "maps": maps,
            "losses": [l1, l2, both], "changes": [[d1], [d2], [d1, d2]]}


def loss_rows(figure: str, result: dict) -> list[dict]:
    rows = []
    for k, (changes, loss) in enumerate(zip(result["changes"], result["losses"])):
        where = "; ".join(f"({c['x']:.3f}, {c['y']:.3f}) {c['from']}->{c['to']}" for c in changes)
        rows.append({"figure": figure, "panel": "abc"[k], "N": result["n"] ** 2,
                     "changes": where, **_summary(loss)})
    return rows


def loss_table(rows, path) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False, float_format="%.6g")
    return df
