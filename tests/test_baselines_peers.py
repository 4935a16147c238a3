"""Peers of the VQ maps (vqmdp.baselines.peers): learned trees, k-means VQ, compressors."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from sklearn.tree import DecisionTreeClassifier

from vqmdp import dp
from vqmdp.baselines import peers
from vqmdp.samap import StateActionMap
from vqmdp.tasks import puddle
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking


def blocky_policy(n, block, M=4, seed=0):
    """A map made of constant square blocks: a small tree fits it exactly."""
    rng = np.random.default_rng(seed)
    k = -(-n // block)
    blocks = rng.integers(0, M, size=(k, k))
    iy, ix = np.divmod(np.arange(n * n), n)
    return blocks[iy // block, ix // block]


@pytest.fixture(scope="module")
def puddle10():
    model = puddle.build_model(10, reward_points_per_axis=2)
    res = dp.value_iteration(model, theta=1e-8)
    d = vqd.distortion_table("state_value", model, res.V, res.policy, controls=puddle.CONTROLS,
                             states=np.arange(100))
    return model, res, d


# ----------------------------------------------------------------------------- VIPER weights
def test_regret_is_max_minus_min_q_from_an_independent_backup(puddle10):
    model, res, d = puddle10
    Q = dp.q_values(model, res.V)
    assert_allclose(peers.regret_weights(d), Q.max(axis=1) - Q.min(axis=1), atol=1e-9)
    # goal cells: every action has the same value, so nothing is lost by any choice
    assert np.all(peers.regret_weights(d)[model.terminal] == 0)


# ----------------------------------------------------------------------------- learned trees
@pytest.mark.parametrize("n, leaves, seed", [(12, None, 0), (12, 6, 1), (17, 20, 2), (20, 3, 3)])
def test_coded_tree_equals_sklearn_on_every_cell(n, leaves, seed):
    """The reduced, coded tree read off its bits is the fitted classifier, cell by cell."""
    rng = np.random.default_rng(seed)
    policy = blocky_policy(n, 3, seed=seed)
    w = rng.random(n * n) + 0.1
    tree = peers.decision_tree_policy(policy, n, 4, w, max_leaf_nodes=leaves)
    clf = DecisionTreeClassifier(max_leaf_nodes=leaves, random_state=0)
    clf.fit(peers.cell_centres(n), policy, sample_weight=w)
    assert_array_equal(tree.to_policy(), clf.predict(peers.cell_centres(n)))
    # reduction only removes or shares nodes
    assert tree.n_nodes <= clf.tree_.node_count - clf.get_n_leaves()
    assert tree.n_leaves <= clf.get_n_leaves()


def test_unlimited_tree_reproduces_the_map_exactly():
    n = 24
    policy = blocky_policy(n, 4, seed=5)
    tree = peers.decision_tree_policy(policy, n, 4, np.ones(n * n))
    assert_array_equal(tree.to_policy(), policy)


def test_identical_sub_trees_are_shared():
    """A map whose four quadrants repeat one pattern needs the pattern's nodes only once."""
    n = 16
    iy, ix = np.divmod(np.arange(n * n), n)
    policy = ((ix % 8) >= 4).astype(int) + 2 * ((iy % 8) >= 4)
    tree = peers.decision_tree_policy(policy, n, 4, np.ones(n * n))
    assert_array_equal(tree.to_policy(), policy)
    clf = DecisionTreeClassifier(random_state=0).fit(peers.cell_centres(n), policy)
    assert tree.n_nodes < clf.tree_.node_count - clf.get_n_leaves()
    assert tree.n_leaves == clf.get_n_leaves()


def test_size_is_the_bits_written():
    n = 20
    tree = peers.decision_tree_policy(blocky_policy(n, 5, seed=2), n, 4, np.ones(n * n))
    w = int(np.ceil(np.log2(tree.n_nodes + 4)))
    record = 1 + int(np.ceil(np.log2(n))) + 2 * w           # axis, boundary 1..19 (5 bit), 2 fields
    assert tree.size_bits == tree.n_nodes * record == tree.to_bits().size
    assert len(tree.tobytes()) == -(-tree.size_bits // 8)


def test_hand_tree_coding_and_lookup():
    """Root: x >= 3/4 -> node 1, else action 2; node 1: y >= 1/4 -> action 0, else action 3."""
    n, M = 4, 4
    t = peers.LearnedTreePolicy(axis=[0, 1], split=[3, 1], fields=[[M + 1, 2], [0, 3]], n=n,
                                n_actions=M)
    # N_node = 2, fields ceil(log2 6) = 3 bit, boundary 2 bit: records 1 + 2 + 6 = 9 bit
    assert t.size_bits == 18
    bits = "".join(map(str, t.to_bits()))
    assert bits == "0" "11" "101" "010" + "1" "01" "000" "011"
    assert_array_equal(t.lookup([0.1, 0.74, 0.75, 0.9, 0.9, 1.0], [0.5, 0.5, 0.5, 0.3, 0.2, 0.0]),
                       [2, 2, 0, 0, 3, 3])
    assert_array_equal(t.to_policy().reshape(n, n),
                       [[2, 2, 2, 3], [2, 2, 2, 0], [2, 2, 2, 0], [2, 2, 2, 0]])


def test_single_action_map_keeps_one_node():
    tree = peers.decision_tree_policy(np.full(100, 3), 10, 4, np.ones(100))
    assert tree.n_nodes == 1
    assert_array_equal(tree.to_policy(), 3)


def test_bad_learned_trees_are_refused():
    with pytest.raises(ValueError, match="split"):
        peers.LearnedTreePolicy([0], [4], [[0, 1]], 4, 4)
    with pytest.raises(ValueError, match="fields"):
        peers.LearnedTreePolicy([0], [2], [[0, 5]], 4, 4)
    with pytest.raises(ValueError, match="weights"):
        peers.decision_tree_policy(np.zeros(16, int), 4, 4, np.zeros(16))


def test_puddle_tree_keeps_the_weighted_actions(puddle10):
    """With VIPER weights the full tree may differ only where no action loses value."""
    model, res, d = puddle10
    w = peers.regret_weights(d)
    tree = peers.decision_tree_policy(res.policy, 10, 4, w)
    pol = tree.to_policy()
    differ = pol != res.policy
    assert np.all(w[differ] == 0)
    assert_allclose(d[np.arange(100), pol], 0, atol=1e-12)


# ----------------------------------------------------------------------------- k-means VQ
def test_kmeans_vq_with_enough_codewords_is_lossless():
    n = 12
    policy = blocky_policy(n, 4, seed=1)
    b = Blocking((n, n), (1, n))
    distinct = np.unique(b.vectors(policy), axis=0).shape[0]
    vq = peers.kmeans_vqmap(policy, b, 4, distinct)
    assert_array_equal(vq.to_policy(), policy)
    assert vq.size_bits == n * int(np.ceil(np.log2(distinct))) + distinct * n * 2   # Eq. 3.18


def test_kmeans_codewords_are_the_majority_action_of_their_cluster():
    n = 20
    rng = np.random.default_rng(4)
    policy = rng.integers(0, 4, n * n)
    b = Blocking((n, n), (1, n))
    vq = peers.kmeans_vqmap(policy, b, 4, 3)
    vectors = b.vectors(policy)
    for c in range(vq.n_codewords):
        members = vectors[vq.omega == c]
        assert len(members)
        counts = np.stack([(members == a).sum(axis=0) for a in range(4)])   # (M, N_eps)
        assert_array_equal(vq.codebook[c], np.argmax(counts, axis=0))


def test_kmeans_refuses_more_codewords_than_vectors():
    with pytest.raises(ValueError, match="n_codewords"):
        peers.kmeans_vqmap(np.zeros(100, int), Blocking((10, 10), (1, 10)), 4, 11)


# ----------------------------------------------------------------------------- compressors
@pytest.mark.parametrize("name", sorted(peers.COMPRESSORS))
def test_compressors_round_trip_and_count_bits(name):
    policy = blocky_policy(40, 5, seed=3)
    packed = StateActionMap(policy, 4).tobytes()
    blob = peers.COMPRESSORS[name](packed)
    assert peers.decompress(name, blob) == packed
    assert peers.compressed_sizes(policy, 4, (name,))[name] == 8 * len(blob)


def test_compressors_shrink_a_regular_map_and_not_a_random_one():
    regular = peers.compressed_sizes(blocky_policy(100, 20, seed=0), 4)
    noise = peers.compressed_sizes(np.random.default_rng(0).integers(0, 4, 10_000), 4)
    assert all(bits < 2 * 10_000 / 4 for bits in regular.values())
    assert all(bits > 0.95 * 2 * 10_000 for bits in noise.values())


def test_unknown_compressor_is_refused():
    with pytest.raises(ValueError, match="unknown"):
        peers.compressed_sizes(np.zeros(4, int), 4, ("brotli",))
