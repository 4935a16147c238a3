"""vqmdp.experiments.puddle_loss (Sec. 4.1.1, Fig. 4.1-4.3): value lost when actions change.

Everything is checked against a second implementation written here: dense transition
matrices of the changed map, reachability by fixed-point iteration, and a dense solve on the
states that reach the goal with probability 1 (the others have infinite loss).
"""
from __future__ import annotations

import numpy as np
import pytest
from conftest import exact_policy_values
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import store
from vqmdp.experiments import puddle_loss
from vqmdp.mdp.stored import save_mdp
from vqmdp.tasks import puddle

N_SIDE = 10
ACTIONS = list(puddle.ACTIONS)     # left, right, down, up


# ----------------------------------------------------------------------------- reference
def dense_policy_matrix(sparse, policy):
    N, M = sparse.n_states, sparse.n_actions
    P = np.zeros((N, N))
    for s in range(N):
        if sparse.terminal[s]:
            continue
        r = s * M + int(policy[s])
        lo, hi = sparse.indptr[r], sparse.indptr[r + 1]
        np.add.at(P[s], sparse.succ[lo:hi], sparse.prob[lo:hi])
    return P


def ref_values(sparse, policy):
    """V^pi, -inf where pi may never reach a final state (dense, independent of vqmdp.dp)."""
    P = dense_policy_matrix(sparse, policy)
    terminal = np.asarray(sparse.terminal, bool)
    edge = P > 0
    reach = terminal.copy()                         # can reach a final state
    while True:
        new = reach | (~terminal & edge[:, reach].any(axis=1))
        if (new == reach).all():
            break
        reach = new
    bad = ~reach                                    # may reach a state that cannot
    while True:
        new = bad | (~terminal & edge[:, bad].any(axis=1))
        if (new == bad).all():
            break
        bad = new
    good = ~bad & ~terminal
    V = np.full(sparse.n_states, -np.inf)
    V[terminal] = sparse.terminal_value[terminal]
    r = sparse.reward[np.arange(sparse.n_states), policy]
    A = np.eye(good.sum()) - P[np.ix_(good, good)]
    b = r[good] + P[np.ix_(good, terminal)] @ sparse.terminal_value[terminal]
    V[good] = np.linalg.solve(A, b)
    return V


def ref_loss(sparse, policy, V, changes):
    changed = np.array(policy, copy=True)
    for s, a in changes:
        changed[s] = a
    Vc = ref_values(sparse, changed)
    loss = np.full(V.shape, np.inf)
    ok = np.isfinite(Vc)
    loss[ok] = V[ok] - Vc[ok]
    return changed, loss


def summary(loss):
    finite = np.isfinite(loss)
    return int((~finite).sum()), float(loss[finite].sum())


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def stores(tmp_path_factory, model10, vi10):
    res = vi10[0]
    d = tmp_path_factory.mktemp("loss")
    mdp_path, vi_path = d / "mdp.zarr", d / "vi.zarr"
    save_mdp(mdp_path, model10)
    store.write_store(vi_path, {"V": res.V, "policy": res.policy.astype(np.uint8),
                                "terminal": model10.terminal}, {"n": N_SIDE})
    return mdp_path, vi_path


@pytest.fixture(scope="module")
def base(model10, vi10):
    sparse = model10.to_sparse()
    policy = vi10[0].policy.copy()
    V = ref_values(sparse, policy)
    assert np.all(np.isfinite(V))
    return sparse, policy, V


@pytest.fixture(scope="module")
def all_single_changes(base):
    """(s, a) -> (stranded states, finite loss) for every change of every non-final state."""
    sparse, policy, V = base
    out = {}
    for s in np.flatnonzero(~sparse.terminal):
        for a in range(sparse.n_actions):
            if a != policy[s]:
                out[(int(s), a)] = summary(ref_loss(sparse, policy, V, [(s, a)])[1])
    return out


# ----------------------------------------------------------------------------- value_loss
def test_map_values_is_the_exact_evaluation(base):
    sparse, policy, V = base
    assert_allclose(puddle_loss.map_values(sparse, policy), V, atol=1e-9)
    assert_allclose(V, exact_policy_values(sparse, policy), atol=1e-9)


def test_value_loss_finite_change(base, all_single_changes):
    sparse, policy, V = base
    finite = [k for k, (st, fl) in all_single_changes.items() if st == 0 and fl > 1.0]
    assert len(finite) > 20
    for s, a in finite[:: max(1, len(finite) // 6)]:
        changed, loss = puddle_loss.value_loss(sparse, policy, V, [(s, a)])
        assert changed[s] == a and policy[s] != a
        assert_array_equal(np.delete(changed, s), np.delete(policy, s))
        V_changed = exact_policy_values(sparse, changed)
        assert np.all(np.isfinite(loss))
        assert_allclose(loss, V - V_changed, atol=1e-9)
        assert loss[s] > 0 and loss.sum() > 1.0
        # the policy passed in is not modified
        assert policy[s] != a


def test_value_loss_stranding_changes_are_infinite_where_the_reference_says(base):
    """On n = 10 no single change strands a state (the noise always lets the robot out); the
    whole left column pushed into the wall does (50 states). A 2 x 2 block pointed into its
    corner, or half the column, nearly traps: finite but huge losses."""
    sparse, policy, V = base
    n = N_SIDE
    column = [(iy * n, ACTIONS.index("left")) for iy in range(n)]
    corner = [(0, 0), (1, 0), (n, 2), (n + 1, 2)]     # bottom-left corner: left / down
    for changes in (column, corner, column[:5]):
        changed, loss = puddle_loss.value_loss(sparse, policy, V, changes)
        _, ref = ref_loss(sparse, policy, V, changes)
        assert_array_equal(np.isinf(loss), np.isinf(ref))
        assert np.all(loss[np.isinf(loss)] == np.inf)               # +inf, never -inf or nan
        assert not np.any(np.isnan(loss))
        ok = np.isfinite(ref)
        assert_allclose(loss[ok], ref[ok], atol=1e-8)
        for s, a in changes:
            assert changed[s] == a
    _, loss = puddle_loss.value_loss(sparse, policy, V, column)
    assert np.isinf(loss).sum() >= n                  # at least the column itself
    _, loss = puddle_loss.value_loss(sparse, policy, V, corner)
    assert np.isfinite(loss).all() and loss.sum() > 1000


def test_value_loss_two_changes(base):
    sparse, policy, V = base
    free = np.flatnonzero(~sparse.terminal)
    s1, s2 = int(free[3]), int(free[40])
    changes = [(s1, (policy[s1] + 1) % 4), (s2, (policy[s2] + 2) % 4)]
    changed, loss = puddle_loss.value_loss(sparse, policy, V, changes)
    ref_changed, ref = ref_loss(sparse, policy, V, changes)
    assert_array_equal(changed, ref_changed)
    assert_array_equal(np.isinf(loss), np.isinf(ref))
    ok = np.isfinite(ref)
    assert_allclose(loss[ok], ref[ok], atol=1e-8)


# ----------------------------------------------------------------------------- Fig. 4.1
def test_one_change(stores, base):
    sparse, policy, V = base
    result = puddle_loss.one_change(*stores, x=0.35, y=0.62, action="down")
    s = 6 * N_SIDE + 3
    assert result["n"] == N_SIDE
    (desc,) = result["changes"][0]
    assert desc["state"] == s and desc["to"] == "down" and desc["from"] == ACTIONS[policy[s]]
    assert (desc["x"], desc["y"]) == pytest.approx((0.35, 0.65))
    assert result["maps"][0][s] == ACTIONS.index("down")
    _, ref = ref_loss(sparse, policy, V, [(s, ACTIONS.index("down"))])
    loss = result["losses"][0]
    assert_array_equal(np.isinf(loss), np.isinf(ref))
    assert_allclose(loss[np.isfinite(ref)], ref[np.isfinite(ref)], atol=1e-8)
    # a point on the far edge belongs to the last cell
    edge = puddle_loss.one_change(*stores, x=1.0, y=0.0, action="left")
    assert edge["changes"][0][0]["state"] == N_SIDE - 1


# ----------------------------------------------------------------------------- Fig. 4.2
def test_most_serious_change_is_the_brute_force_maximum(stores, base, all_single_changes):
    sparse, policy, V = base
    result = puddle_loss.most_serious_change(*stores)
    ranked = sorted(all_single_changes.items(), key=lambda kv: kv[1], reverse=True)
    (best, key), (_, runner_up) = ranked[0], ranked[1]
    assert key > runner_up                  # a unique maximum: the test can tell them apart
    (desc,) = result["changes"][0]
    a = ACTIONS.index(desc["to"])
    assert (desc["state"], a) == best
    assert desc["from"] == ACTIONS[policy[best[0]]]
    assert summary(result["losses"][0]) == (key[0], pytest.approx(key[1], abs=1e-7))
    expected = policy.copy()
    expected[best[0]] = best[1]
    assert_array_equal(result["maps"][0], expected)
    assert_array_equal(result["policy"], policy)


# ----------------------------------------------------------------------------- Fig. 4.3
def brute_force_pair(sparse, policy, V, n):
    singles = {}

    def single(change):
        if change not in singles:
            singles[change] = ref_loss(sparse, policy, V, [change])[1]
        return singles[change]

    best, best_gain = None, None
    for s in range(n * n):
        iy, ix = divmod(s, n)
        for toward, back, (dx, dy) in (("right", "left", (1, 0)), ("up", "down", (0, 1))):
            if ix + dx >= n or iy + dy >= n:
                continue
            t = (iy + dy) * n + ix + dx
            if sparse.terminal[s] or sparse.terminal[t]:
                continue
            c1, c2 = (s, ACTIONS.index(toward)), (t, ACTIONS.index(back))
            if policy[s] == c1[1] or policy[t] == c2[1]:
                continue
            l1, l2 = single(c1), single(c2)
            if not (np.isfinite(l1).all() and np.isfinite(l2).all()):
                continue
            both = ref_loss(sparse, policy, V, [c1, c2])[1]
            stranded, finite = summary(both)
            gain = (stranded, finite - l1.sum() - l2.sum())
            if best_gain is None or gain > best_gain:
                best, best_gain = (c1, c2, l1, l2, both), gain
    return best, best_gain


def test_synergic_pair(stores, base):
    sparse, policy, V = base
    result = puddle_loss.synergic_pair(*stores)
    (c1, c2, l1, l2, both), gain = brute_force_pair(sparse, policy, V, N_SIDE)
    d1, d2 = result["changes"][0][0], result["changes"][1][0]
    assert (d1["state"], ACTIONS.index(d1["to"])) == c1
    assert (d2["state"], ACTIONS.index(d2["to"])) == c2
    assert result["changes"][2] == [d1, d2]
    # the two states are neighbours facing each other
    (y1, x1), (y2, x2) = divmod(c1[0], N_SIDE), divmod(c2[0], N_SIDE)
    assert abs(y1 - y2) + abs(x1 - x2) == 1
    assert {d1["to"], d2["to"]} in ({"right", "left"}, {"up", "down"})
    L1, L2, LB = result["losses"]
    assert_allclose(L1, l1, atol=1e-8)
    assert_allclose(L2, l2, atol=1e-8)
    assert_array_equal(np.isinf(LB), np.isinf(both))
    assert np.isfinite(L1).all() and np.isfinite(L2).all()
    # synergy: together they lose more than the two apart
    stranded, finite = summary(LB)
    assert stranded > 0 or finite > L1.sum() + L2.sum()
    assert (stranded, finite - L1.sum() - L2.sum()) == (gain[0], pytest.approx(gain[1], abs=1e-7))
    ok = np.isfinite(both)
    assert_allclose(LB[ok], both[ok], atol=1e-8)
    m1, m2, m12 = result["maps"]
    for m, changes in ((m1, [c1]), (m2, [c2]), (m12, [c1, c2])):
        expected = policy.copy()
        for s, a in changes:
            expected[s] = a
        assert_array_equal(m, expected)


# ----------------------------------------------------------------------------- rows for the CSV
def test_loss_rows(stores, tmp_path):
    pair = puddle_loss.synergic_pair(*stores)
    rows = puddle_loss.loss_rows("4.3", pair)
    assert [r["panel"] for r in rows] == ["a", "b", "c"]
    assert all(r["figure"] == "4.3" and r["N"] == N_SIDE ** 2 for r in rows)
    for r, loss in zip(rows, pair["losses"]):
        assert (r["stranded_states"], r["finite_loss"]) == (summary(loss)[0],
                                                             pytest.approx(summary(loss)[1]))
    d1, d2 = pair["changes"][0][0], pair["changes"][1][0]
    fmt = "({:.3f}, {:.3f}) {}->{}"
    assert rows[0]["changes"] == fmt.format(d1["x"], d1["y"], d1["from"], d1["to"])
    assert rows[2]["changes"] == "; ".join([rows[0]["changes"], rows[1]["changes"]])
    one = puddle_loss.one_change(*stores, x=0.35, y=0.62, action="down")
    r = puddle_loss.loss_rows("4.1", one)
    assert len(r) == 1 and r[0]["changes"].startswith("(0.350, 0.650) ")
    assert r[0]["changes"].endswith("->down")
    df = puddle_loss.loss_table(r + rows, tmp_path / "loss.csv")
    assert list(df.columns) == ["figure", "panel", "N", "changes", "stranded_states", "finite_loss"]
    assert len(df) == 4
