"""vqmdp.vq.distortion: state-value (Eq. 3.22), difference-count (Eq. 7.1) and
control-input (Eq. 7.3) distortions, and their per-vector layout."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from conftest import exact_policy_values
from vq_reference import ref_nu_eps
from vqmdp.mdp import SparseMDP
from vqmdp.tasks import puddle
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking

S2 = 0.05 * np.sqrt(2.0)
# |x_a - x_b| for (left, right, down, up), each a move of 0.05 along one axis
PUDDLE_GAP = np.array([[0.0, 0.1, S2, S2],
                       [0.1, 0.0, S2, S2],
                       [S2, S2, 0.0, 0.1],
                       [S2, S2, 0.1, 0.0]])


def ref_q(sparse, V):
    """Q(s, a) = R(s, a) + sum_s' P^a_ss' V(s') straight from the CSR rows (numpy only)."""
    N, M = sparse.n_states, sparse.n_actions
    rows = np.repeat(np.arange(N * M), np.diff(sparse.indptr))
    PV = np.bincount(rows, weights=sparse.prob * V[sparse.succ], minlength=N * M)
    return sparse.reward + PV.reshape(N, M)


def chain_mdp():
    """States 0, 1 and a final state 2 worth 10. a0 "walk": to s + 1 or stay, 1/2 each, reward
    -1; a1 "jump": to 2, reward -3. Optimal: V = (7, 8, 10), pi = (jump, walk)."""
    return SparseMDP(3, 2, [0, 2, 3, 5, 6, 6, 6], [0, 1, 2, 1, 2, 2],
                     [0.5, 0.5, 1.0, 0.5, 0.5, 1.0],
                     [[-1.0, -3.0], [-1.0, -3.0], [0.0, 0.0]], [False, False, True],
                     [0.0, 0.0, 10.0])


# ----------------------------------------------------------------------------- state value
def test_state_value_chain_closed_form():
    mdp = chain_mdp()
    # optimal map: Q = [[-1 + 7/2 + 8/2, 7], [-1 + 8/2 + 10/2, 7]] = [[6.5, 7], [8, 7]]
    d = vqd.state_value_distortion(mdp, [7.0, 8.0, 10.0], [1, 0, 0])
    assert_allclose(d, [[0.5, 0.0], [0.0, 1.0], [0.0, 0.0]], atol=1e-14)
    # the walking map, V^walk = (6, 8, 10): jumping at 0 is an improvement, d < 0
    d = vqd.state_value_distortion(mdp, [6.0, 8.0, 10.0], [0, 0, 0])
    assert_allclose(d, [[0.0, -1.0], [0.0, 1.0], [0.0, 0.0]], atol=1e-14)


@pytest.mark.parametrize("n", [10, 20])
def test_state_value_equals_eq_3_22(n, request):
    model = request.getfixturevalue(f"model{n}")
    res = request.getfixturevalue(f"vi{n}")[1]
    sparse = model.to_sparse()
    # V^pi of the map by an independent sparse solve, then Eq. 3.22 with numpy
    Vpi = exact_policy_values(sparse, res.policy)
    ref = Vpi[:, None] - ref_q(sparse, Vpi)
    ref[sparse.terminal] = 0.0
    for mdp in (sparse, model):                     # SparseMDP and SeparableGridMDP agree
        d = vqd.state_value_distortion(mdp, res.V, res.policy)
        assert d.shape == (n * n, 4)
        assert_allclose(d, ref, atol=1e-6, rtol=0)
    assert ref.max() > 1.0                          # not a table of zeros


@pytest.mark.parametrize("which", [0, 1])
def test_state_value_sign_and_zeros_for_optimal_map(vi10, model10, which):
    res = vi10[which]
    mdp = model10 if which == 0 else model10.to_sparse()
    d = vqd.state_value_distortion(mdp, res.V, res.policy)
    assert d.min() >= -1e-9
    s = np.arange(d.shape[0])
    assert np.all(d[s, res.policy] == 0.0)          # exactly, not up to the solver residual
    assert np.all(d[model10.terminal] == 0.0)
    assert_array_equal(np.flatnonzero(model10.terminal), [99])   # X_f = (0.9, 1)^2: one cell
    # outside the goal some change of action costs something somewhere
    assert np.all(d[~model10.terminal].max(axis=1) > 0)


def test_zero_where(vi10, model10):
    res = vi10[1]
    full = vqd.state_value_distortion(model10, res.V, res.policy)
    mask = np.zeros(100, bool)
    mask[[0, 17, 55]] = True
    d = vqd.state_value_distortion(model10, res.V, res.policy, zero_where=mask)
    assert np.all(d[mask] == 0.0)
    assert_array_equal(d[~mask], full[~mask])
    assert np.any(full[mask] != 0.0)
    for measure in ("state_value", "difference_count", "control_input"):
        d = vqd.distortion_table(measure, model10, res.V, res.policy,
                                 controls=puddle.CONTROLS, zero_where=mask)
        assert np.all(d[mask] == 0.0)


# ----------------------------------------------------------------------------- Eq. 7.1, 7.3
def test_difference_count_eq_7_1():
    d = vqd.difference_count_distortion([0, 3, 1, 2, 1], 4, terminal=[False, False, True, False, False])
    assert_array_equal(d, [[0, 1, 1, 1],
                           [1, 1, 1, 0],
                           [0, 0, 0, 0],
                           [1, 1, 0, 1],
                           [1, 0, 1, 1]])
    assert_array_equal(vqd.difference_count_distortion([1, 0], 2), [[1, 0], [0, 1]])


def test_difference_count_on_puddle(vi10, model10):
    res = vi10[1]
    d = vqd.distortion_table("difference_count", model10, res.V, res.policy)
    expected = (np.arange(4)[None, :] != res.policy[:, None]).astype(float)
    expected[model10.terminal] = 0.0
    assert_array_equal(d, expected)
    assert set(np.unique(d)) == {0.0, 1.0}


def test_control_input_eq_7_3_by_hand():
    assert_allclose(puddle.CONTROLS, [[-0.05, 0], [0.05, 0], [0, -0.05], [0, 0.05]])
    d = vqd.control_input_distortion([0, 1, 2, 3], puddle.CONTROLS)
    assert_allclose(d, PUDDLE_GAP, atol=1e-15)
    assert_allclose(d[0, 1], 0.1)                   # left vs right
    assert_allclose(d[0, 3], 0.05 * np.sqrt(2))     # left vs up
    # scalar controls (torques, Eq. 7.6) are 1-D: |tau_pi - tau|
    d = vqd.control_input_distortion([0, 2], [-1.0, 0.5, 2.0], terminal=[False, True])
    assert_allclose(d, [[0.0, 1.5, 3.0], [0.0, 0.0, 0.0]])


def test_control_input_on_puddle(vi10, model10):
    res = vi10[1]
    d = vqd.distortion_table("control_input", model10, res.V, res.policy, controls=puddle.CONTROLS)
    expected = PUDDLE_GAP[res.policy]
    expected[model10.terminal] = 0.0
    assert_allclose(d, expected, atol=1e-15)


def test_errors(vi10, model10):
    res = vi10[1]
    bad = res.policy.copy()
    bad[7] = 4
    with pytest.raises(ValueError, match=r"policy\[7\] = 4"):
        vqd.state_value_distortion(model10, res.V, bad)
    with pytest.raises(ValueError, match=r"policy\[1\] = -1"):
        vqd.difference_count_distortion([0, -1], 2)
    with pytest.raises(ValueError, match="one entry per state"):
        vqd.difference_count_distortion([0, 1], 2, terminal=[False])
    with pytest.raises(ValueError, match="control vector"):
        vqd.distortion_table("control_input", model10, res.V, res.policy)
    with pytest.raises(ValueError, match="must be one of"):
        vqd.distortion_table("euclidean", model10, res.V, res.policy)


# ----------------------------------------------------------------------------- layout
@pytest.mark.parametrize("widths", [(1, 10), (2, 5), (10, 10), (5, 1), (1, 1)])
def test_blocked_layout(vi10, model10, widths):
    res = vi10[1]
    d = vqd.state_value_distortion(model10, res.V, res.policy)
    b = Blocking((10, 10), widths)
    t = vqd.blocked(d, b)
    assert t.shape == (b.n_vectors, b.n_elements, 4)
    assert t.dtype == np.float64 and t.flags["C_CONTIGUOUS"]
    assert_array_equal(t, b.vectors(d))
    nu, eps = ref_nu_eps((10, 10), widths, np.arange(100))
    assert_array_equal(t[nu, eps], d)
    # integer tables (difference count) come back as float64 too
    t = vqd.blocked(np.ones((100, 4), dtype=np.int64), b)
    assert t.dtype == np.float64 and t.flags["C_CONTIGUOUS"]
