"""vqmdp.kdtree: the coded k-d tree format, CART on any grid, and our pruned trees, against
the peers' CART tree, brute force over every pruning, and the map itself."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from vqmdp import kdtree
from vqmdp.baselines import peers


def intricate(n=20, M=4, seed=0):
    """A map of diagonal stripes with a notch, and a distortion that is 0 at its actions."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:n, 0:n]
    policy = (((xx + yy) // 7 + (xx > 12)) % M).ravel()
    d = rng.random((n * n, M)) + 0.1
    d[np.arange(n * n), policy] = 0.0
    return policy, d


@pytest.mark.parametrize("leaves", [4, 16, 64])
def test_cart_is_the_peers_tree_with_its_size(leaves):
    """On the puddle world's n x n grid our CART k-d tree is the peers' LearnedTreePolicy: the
    same actions at every cell and the same N_node (1 + ceil(log2 n) + 2 ceil(log2(N + M)))."""
    policy, d = intricate()
    w = peers.regret_weights(d)
    peer = peers.decision_tree_policy(policy, 20, 4, w, max_leaf_nodes=leaves)
    ours = kdtree.cart(policy, (20, 20), 4, w, max_leaf_nodes=leaves)
    np.testing.assert_array_equal(ours.to_policy(), peer.to_policy())
    assert ours.size_bits == peer.size_bits == peer.n_nodes * (1 + 5 + 2 * ours.field_bits)
    conv = kdtree.from_learned(peer)
    np.testing.assert_array_equal(conv.to_policy(), peer.to_policy())
    assert conv.size_bits == peer.size_bits


def test_the_full_tree_is_the_map_and_every_pruning_keeps_the_leaf_rule():
    policy, d = intricate()
    g = kdtree.grow(d, (20, 20), policy)
    full = g.tree(g.full_leaves)
    np.testing.assert_array_equal(full.to_policy(), policy)
    for L in (2, 5, 17, 40):
        t = g.tree(L)
        assert t.n_leaves <= L
        label, ids = g.leaves(L)
        assert len(ids) <= L
        # every cell reads its leaf's action of least summed distortion (Eq. 3.26)
        best = np.array([np.argmin(d[label == j].sum(axis=0)) for j in ids])
        np.testing.assert_array_equal(t.to_policy(), best[np.searchsorted(ids, label)])


def _subtrees(g):
    """Every pruning of the full tree (as the set of nodes that stay internal), brute force."""
    left, right = g.left, g.right

    def options(j):
        if left[j] < 0:
            return [frozenset()]
        out = [frozenset()]                               # j becomes a leaf
        for a, b in itertools.product(options(left[j]), options(right[j])):
            out.append(frozenset({j}) | a | b)
        return out

    return options(0)


def test_weakest_link_pruning_is_the_least_distortion_for_its_leaves():
    """Each tree of the pruning sequence has the least summed distortion of all prunings of
    the full tree with at most as many leaves (Breiman et al.'s weakest-link result),
    checked against every pruning of a small tree."""
    policy, d = intricate(n=6, M=3, seed=3)
    g = kdtree.grow(d, (6, 6), policy)
    assert 6 <= g.full_leaves <= 20
    subs = _subtrees(g)
    assert len(subs) > 30

    def cost_of(internal):
        stack, total, leaves = [0], 0.0, 0
        while stack:
            j = stack.pop()
            if j in internal:
                stack += [g.left[j], g.right[j]]
            else:
                total += g.cost[j].min()
                leaves += 1
        return total, leaves

    table = [cost_of(s) for s in subs]
    for L in sorted(set(g.leaves_after)):
        label, ids = g.leaves(L)
        got = sum(d[label == j].sum(axis=0).min() for j in ids)
        best = min(c for c, n in table if n <= len(ids))
        assert got == pytest.approx(best, abs=1e-9)


def test_lookups_read_the_bit_string():
    policy, d = intricate(seed=5)
    t = kdtree.grow(d, (20, 20), policy).tree(30)
    bits = t.to_bits()
    assert bits.size == t.size_bits
    assert np.packbits(bits).tobytes() == t.tobytes()
    again = kdtree.KDTreeMap(t.shape, t.n_actions, t.axis, t.cut, t.fields)
    np.testing.assert_array_equal(again.lookup(np.arange(400)), t.to_policy())


def test_a_3d_grid_is_cut_on_every_axis_and_refuses_bad_records():
    rng = np.random.default_rng(2)
    d = rng.random((4 * 6 * 5, 3))
    t = kdtree.grow(d, (4, 6, 5), None).tree(60)
    assert set(t.axis.tolist()) == {0, 1, 2} and t.axis_bits == 2 and t.cut_bits == 3
    with pytest.raises(ValueError, match="cell boundary"):
        kdtree.KDTreeMap((4, 6, 5), 3, [0], [4], [[0, 1]])
    with pytest.raises(ValueError, match="fields"):
        kdtree.KDTreeMap((4, 6, 5), 3, [0], [2], [[0, 4]])
