"""vqmdp compress on going to ball (experiments.mapsearch.FactoredModel) against the exhaustive
search on a tiny grid: every blocking of Eq. 6.14, every candidate of every kind evaluated."""
from __future__ import annotations

import numpy as np
import pytest

from vqmdp.experiments import mapsearch as ms
from vqmdp.mdp import factored as fm
from vqmdp.tasks import ball as tb

TINY = tb.BallGrid(n_x=5, n_y=4, n_theta=6, r_edges=(150.0, 450.0, 1350.0, 3150.0), n_phi=5)
LEAVES = (2, 5, 10, 20, 50, 100, 200, 500)
N_C = (2, 4, 8, 16, 32, 64)
KINDS = ("plain", "vq", "dlvq", "cart", "kdtree")   # partitioned: as on the puddle world


@pytest.fixture(scope="module")
def model():
    terminal = tb.terminal_mask(TINY)
    op = fm.FactoredMDP(tb.factor_tables(TINY, 3000, 2000, seed=5), terminal)
    costs = fm.value_iteration(op).costs
    policy = fm.greedy(fm.q_costs(op, costs), terminal)
    return ms.FactoredModel(TINY, op, costs, policy, tb.OffField("leave", "corners", True),
                            n_parts=3, min_elements=10, max_elements=200), costs


def run(model, full, **mode):
    m = model[0]
    return ms.search(m, None, m.policy, TINY.shape, full=full, n_codewords=N_C,
                     leaf_counts=LEAVES, kinds=KINDS, top_blockings=2, **mode)


def per_kind(res):
    out = dict(res["runners_up"])
    if res["chosen"] is not None:
        out[res["chosen"]["kind"]] = res["chosen"]
    return out


def test_minus_J_is_the_mean_cost_over_the_cells_trials_start_in(model):
    m, costs = model
    steps = costs * fm.COST_UNIT
    off = tb.off_field_mask(TINY, "corners")
    live = ~m.terminal & ~off & (costs < fm.SATURATED)
    assert (m.live == live).all() and live.sum() > 500
    # the uncompressed map's -J is value iteration's mean cost there, to the rounding: each
    # backup rounds by at most 0.005 step and a cost of c steps is c backups deep
    assert m.minus_J(m.policy) == pytest.approx(steps[live].mean(), rel=0.005)
    # actions in the off-field states (no distortion there) cost a map nothing
    other = m.policy.copy()
    other[off] = (other[off] + 1) % m.n_actions
    assert m.minus_J(other) == m.minus_J(m.policy)
    # an action that is not allowed in a live cell strands it
    q = fm.q_costs(m.op, costs)
    s = np.flatnonzero(live & ~np.isfinite(q).all(axis=1))[0]
    bad = m.policy.copy()
    bad[s] = int(np.flatnonzero(~np.isfinite(q[s]))[0])
    assert m.minus_J(bad) == np.inf


@pytest.mark.parametrize("loss", [2.0])   # measured: 9,240 bit fast, 8,670 exhaustive
def test_quality_mode_finds_the_smallest_of_its_candidates(model, loss):
    fast, full = run(model, False, max_loss=loss), run(model, True, max_loss=loss)
    assert fast["chosen"]["minus_J"] <= fast["plain_minus_J"] + loss + 1e-9
    f, e = per_kind(fast), per_kind(full)
    assert {"plain", "kdtree", "vq"} <= set(f) and set(f) <= set(e)
    # kinds whose candidates do not depend on the blockings: exactly the exhaustive answer
    for kind in ("plain", "cart", "kdtree"):
        assert f.get(kind, {}).get("size_bits") == e.get(kind, {}).get("size_bits"), kind
    # the ball's VQ kinds: the exhaustive smallest among the blockings the fast search took
    t = full["tried"]
    ok = t[t["minus_J"] <= full["threshold_minus_J"] + 1e-9]
    for kind in ("vq", "dlvq"):
        blockings = {p.split(" ")[0] for p in fast["tried"].query("kind == @kind")["params"]}
        mine = ok[(ok["kind"] == kind) & ok["params"].str.split(" ").str[0].isin(blockings)]
        if mine.empty:
            assert kind not in f
        else:
            assert f[kind]["size_bits"] == int(mine["size_bits"].min()), kind
    assert full["cost"]["blockings_searched"] > fast["cost"]["blockings_searched"]
    assert full["chosen"]["size_bits"] <= fast["chosen"]["size_bits"] < 10_800  # the plain map
    assert fast["cost"]["evaluations"] < full["cost"]["evaluations"]
    assert fast["not_applicable"] == []


def test_vq_value_iteration_kinds_do_not_apply(model):
    m = model[0]
    res = ms.search(m, None, m.policy, TINY.shape, max_loss=1.0, kinds=("plain", "vq_vi",
                                                                         "kdtree_vi"))
    assert res["not_applicable"] == ["vq_vi", "kdtree_vi"] and res["missing"] == []


def test_the_simulator_checks_the_chosen_map(model):
    m = model[0]
    check = ms.simulator_check({"task": "ball", "grid": TINY.to_dict()}, n_trials=300)
    res = ms.search(m, None, m.policy, TINY.shape, max_loss=1.0, n_codewords=N_C,
                    leaf_counts=LEAVES, kinds=KINDS, top_blockings=2, check=check)
    sim = res["chosen"]["simulated"]
    assert sim["quality"] <= res["simulated_threshold"] + 1e-9
    assert res["simulated_threshold"] == pytest.approx(res["plain_simulated"]["quality"] + 1.0)
    # quality: the mean steps, a failure counted at the cap
    rate, steps = sim["success_rate"], sim["mean_steps"]
    assert sim["quality"] == pytest.approx(rate * steps + (1 - rate) * sim["max_steps"])
    t = res["tried"]
    assert t["simulated"].notna().sum() >= len(per_kind(res))
