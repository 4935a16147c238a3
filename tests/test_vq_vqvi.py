"""Value iteration for VQ maps (Fig. 4.4, 4.5)."""
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import dp
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap
from vqmdp.vq.vqvi import element_groups, vq_value_iteration


@pytest.fixture(scope="module")
def map20():
    model = puddle.build_model(20)
    result = dp.value_iteration(model, theta=1e-8)
    blocking = Blocking.horizontal((20, 20))
    d = vqd.blocked(vqd.state_value_distortion(model, result.V, result.policy), blocking)
    return model, result, blocking, d


def _vqmap(d, blocking, c):
    return VQMap.from_clustering(lloyd(d, pnn(d, [c])[c].codebook).clustering, blocking, 4)


def test_groups_cover_every_non_final_state_once(map20):
    model, _, blocking, d = map20
    vm = _vqmap(d, blocking, 3)
    ptr, states = element_groups(vm, model.terminal)
    assert ptr[-1] == (~model.terminal).sum()
    assert sorted(states) == list(np.flatnonzero(~model.terminal))
    g = np.repeat(np.arange(ptr.size - 1), np.diff(ptr))
    # each state sits in the group of its vector's codeword and its element index
    assert_array_equal(g, vm.omega[blocking.nu(states)] * blocking.n_elements + blocking.epsilon(states))


@pytest.mark.parametrize("kind", ["separable", "sparse"])
def test_lossless_map_is_left_at_the_optimum(map20, kind):
    """N_c = N_nu: every group is one state, so Fig. 4.4 is plain value iteration at V*."""
    model, result, blocking, d = map20
    mdp = model if kind == "separable" else model.to_sparse()
    vm = _vqmap(d, blocking, blocking.n_vectors)
    res = vq_value_iteration(mdp, vm, V0=result.V, method="free", theta=1e-9)
    assert res.converged
    assert_allclose(res.V, result.V, atol=1e-6)
    # any action it changed was tied with the optimal one (within the solver's accuracy)
    Q = dp.q_values(mdp, result.V)
    new = res.vqmap.to_policy()
    gap = Q.max(axis=1) - Q[np.arange(Q.shape[0]), new]
    assert np.all(gap[~model.terminal] < 1e-6)


def test_monotone_never_lowers_a_value_and_untraps_the_map(map20):
    """Fig. 4.5 on the N = 20^2, N_c = 3 map of Fig. 4.7: PNN + Lloyd leave agents stuck on
    the top wall; after it no run is capped, -J beats the 10^2 map's 21.29 with 160 bit."""
    model, result, blocking, d = map20
    vm = _vqmap(d, blocking, 3)
    before = dp.policy_evaluation(model, vm.to_policy(), max_sweeps=2000).V
    res = vq_value_iteration(model, vm, method="monotone", theta=1e-7, max_sweeps=300)
    assert res.converged and np.all(np.diff(res.value_sums) >= -1e-9)
    after = dp.policy_evaluation(model, res.vqmap.to_policy(), method="direct").V
    assert np.all(after >= before - 1e-6)
    starts = sim.start_points(200)
    ev0 = sim.evaluate(vm.to_policy(), 20, starts, seed=3).summary()
    ev1 = sim.evaluate(res.vqmap.to_policy(), 20, starts, seed=3).summary()
    assert ev0["capped_runs"] > 1000 and ev1["capped_runs"] == 0
    assert res.vqmap.size_bits == 160 and ev1["minus_J_steps"] < 21.29 + 0.1


def test_separable_and_sparse_backups_agree(map20):
    model, result, blocking, d = map20
    vm = _vqmap(d, blocking, 4)
    a = vq_value_iteration(model, vm, method="monotone", theta=1e-8, max_sweeps=100)
    b = vq_value_iteration(model.to_sparse(), vm, method="monotone", theta=1e-8, max_sweeps=100)
    assert_array_equal(a.vqmap.codebook, b.vqmap.codebook)
    assert_allclose(a.V, b.V, atol=1e-8)


def test_bad_arguments(map20):
    model, result, blocking, d = map20
    vm = _vqmap(d, blocking, 2)
    with pytest.raises(ValueError, match="method"):
        vq_value_iteration(model, vm, method="sideways")
    small = VQMap(np.zeros(10, int), np.zeros((1, 10), int), Blocking.horizontal((10, 10)), 4)
    with pytest.raises(ValueError, match="differ"):
        vq_value_iteration(model, small)
