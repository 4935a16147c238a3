"""vqmdp.baselines.tree: binary-tree policies of Sec. 3.6.2 (Fig. 3.14-3.17, Table 3.2).

The references below are written from the thesis text, not from the library: brute-force
area sums over the cells, a plain-Python growth with heapq, and a lookup that carries the
area's rectangle down the tree instead of reading the bit string.
"""
from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vqmdp import dp
from vqmdp.baselines import tree as T
from vqmdp.tasks import puddle
from vqmdp.vq.distortion import state_value_distortion

M4 = 4  # puddle actions


# ----------------------------------------------------------------------------- references
def ref_area_sum(d, n, x0, x1, y0, y1):
    """Sum of d over [x0, x1) x [y0, y1), each cell weighted by the fraction inside."""
    edges = np.arange(n + 1) / n
    ox = np.clip(np.minimum(x1, edges[1:]) - np.maximum(x0, edges[:-1]), 0, None) * n
    oy = np.clip(np.minimum(y1, edges[1:]) - np.maximum(y0, edges[:-1]), 0, None) * n
    return np.einsum("y,x,yxa->a", oy, ox, d.reshape(n, n, -1))


def ref_rect(depth, px, py):
    """Area of a depth-k node: k = 0 the unit square, x halved first (l. 1311, 1321)."""
    kx, ky = (depth + 1) // 2, depth // 2
    return px / 2**kx, (px + 1) / 2**kx, py / 2**ky, (py + 1) / 2**ky


def ref_halves(depth, px, py):
    """(far, near) children: a square splits x, a tall rectangle splits y."""
    x0, x1, y0, y1 = ref_rect(depth, px, py)
    if math.isclose(x1 - x0, y1 - y0):
        return (depth + 1, 2 * px + 1, py), (depth + 1, 2 * px, py)
    assert y1 - y0 > x1 - x0
    return (depth + 1, px, 2 * py + 1), (depth + 1, px, 2 * py)


def ref_grow(d, n, K):
    """Sec. 3.6.2 growth in plain Python: fields (K', 2) in creation order."""
    M = d.shape[1]
    nodes, fields, heap = [(0, 0, 0)], [], []

    def open_node(k):
        row = []
        for s, (cd, cx, cy) in enumerate(ref_halves(*nodes[k])):
            S = ref_area_sum(d, n, *ref_rect(cd, cx, cy))
            a = int(np.argmin(S))
            row.append(a)
            if 2.0**-cd > 1.0 / (n * n):                 # larger than one cell: may split
                heapq.heappush(heap, (-S[a], 2 * k + s))
        fields.append(row)

    open_node(0)
    while len(nodes) < K and heap:
        _, b = heapq.heappop(heap)
        p, s = divmod(b, 2)
        nodes.append(ref_halves(*nodes[p])[s])
        fields[p][s] = M + len(nodes) - 1
        open_node(len(nodes) - 1)
    return np.array(fields)


def ref_lookup(fields, M, x, y):
    """Descend from the root carrying the rectangle; far half (x or y >= mid) is field 0."""
    x0, x1, y0, y1 = 0.0, 1.0, 0.0, 1.0
    node = 0
    while True:
        if math.isclose(x1 - x0, y1 - y0):
            mid = (x0 + x1) / 2
            far = x >= mid
            x0, x1 = (mid, x1) if far else (x0, mid)
        else:
            mid = (y0 + y1) / 2
            far = y >= mid
            y0, y1 = (mid, y1) if far else (y0, mid)
        v = int(fields[node][0 if far else 1])
        if v < M:
            return v
        node = v - M


def random_table(rng, n, M, zero_at_best=False):
    d = rng.random((n * n, M))
    if zero_at_best:
        d[np.arange(n * n), d.argmin(1)] = 0.0
    return d


def blocky_table(rng, n, M, block):
    """d of a policy constant on block x block squares (ties everywhere else): it makes
    same-action nodes and identical sub-trees, the two things the cuts remove."""
    nb = n // block
    pol = rng.integers(0, M, size=(nb, nb)).repeat(block, 0).repeat(block, 1).ravel()
    w = rng.integers(1, 4, size=n * n).astype(float)
    d = np.where(np.arange(M)[None, :] == pol[:, None], 0.0, w[:, None])
    return d, pol


# ----------------------------------------------------------------------------- area sums
@pytest.mark.parametrize("n", [1, 7, 8])
def test_prefix_sums_equal_brute_force(n):
    rng = np.random.default_rng(n)
    d = rng.normal(size=(n * n, 3))
    c = T.area_costs(d)
    np.testing.assert_allclose(c.sums(0, 1, 0, 1), d.sum(0), rtol=1e-12)
    for _ in range(200):
        x0, x1 = np.sort(rng.random(2))
        y0, y1 = np.sort(rng.random(2))
        np.testing.assert_allclose(c.sums(x0, x1, y0, y1), ref_area_sum(d, n, x0, x1, y0, y1),
                                   rtol=1e-9, atol=1e-12)
    for depth in range(0, 9):
        kx, ky = (depth + 1) // 2, depth // 2
        px, py = rng.integers(0, 2**kx), rng.integers(0, 2**ky)
        r = ref_rect(depth, px, py)
        np.testing.assert_allclose(c.sums(*r), ref_area_sum(d, n, *r), rtol=1e-9, atol=1e-12)


def test_whole_cell_areas_are_plain_cell_sums():
    rng = np.random.default_rng(3)
    n = 8
    d = rng.random((n * n, 2))
    # [2/8, 6/8) x [1/8, 3/8): cells ix 2..5, iy 1..2.
    want = d.reshape(n, n, 2)[1:3, 2:6].sum((0, 1))
    np.testing.assert_allclose(T.area_costs(d).sums(0.25, 0.75, 0.125, 0.375), want, rtol=1e-13)


def test_centre_weighting_counts_cells_by_centre():
    rng = np.random.default_rng(4)
    n = 10
    d = rng.random((n * n, 3))
    c = T.area_costs(d, weighting="centre")
    # x in [0.5, 0.75): centres 0.55, 0.65 (ix 5, 6); y in [0, 0.5): iy 0..4.
    np.testing.assert_allclose(c.sums(0.5, 0.75, 0.0, 0.5),
                               d.reshape(n, n, 3)[0:5, 5:7].sum((0, 1)), rtol=1e-12)
    assert np.all(c.sums(0.51, 0.54, 0.0, 1.0) == 0.0)      # no centre inside
    with pytest.raises(ValueError, match="weighting"):
        T.area_costs(d, weighting="corner")


def test_area_costs_rejects_bad_tables():
    with pytest.raises(ValueError, match="n x n"):
        T.area_costs(np.zeros((10, 4)))
    with pytest.raises(ValueError, match="finite"):
        T.area_costs(np.full((4, 2), np.nan))


# ----------------------------------------------------------------------------- growth
def test_max_tree_nodes_by_hand():
    # Areas 2^-k split while 2^-k > 1/n^2: n = 10 splits down to k = 6 (1/64), 2^7 - 1 nodes.
    assert [T.max_tree_nodes(n) for n in (1, 2, 4, 10, 16, 20, 400)] == \
        [0, 3, 15, 127, 255, 511, 2**18 - 1]


@pytest.mark.parametrize("n,M,K", [(5, 3, 24), (8, 4, 60), (6, 2, 71)])
def test_growth_matches_reference(n, M, K):
    d = random_table(np.random.default_rng(n * M), n, M)
    g = T.grow(d, K)
    want = ref_grow(d, n, K)
    assert g.n_nodes == want.shape[0]
    np.testing.assert_array_equal(g.fields(), want)


def test_root_branches_and_alternating_splits():
    g = T.grow(random_table(np.random.default_rng(0), 16, 4), 255)
    leaves = T.BinaryTreePolicy(g.fields(), 4).leaf_areas()
    w, h = leaves["x1"] - leaves["x0"], leaves["y1"] - leaves["y0"]
    # All leaves one cell: every square split x and every tall rectangle split y.
    assert np.allclose(w, 1 / 16) and np.allclose(h, 1 / 16)
    assert (g.depth[1:] >= 1).all()
    # The root's far branch is x >= 1/2 (l. 1311): the first node there has depth 1, px 1.
    far = g.child[0, T.FAR]
    assert (g.depth[far], g.px[far], g.py[far]) == (1, 1, 0)


@pytest.mark.parametrize("n,M", [(16, 4), (8, 3), (4, 2)])
def test_full_growth_reproduces_argmin(n, M):
    d = random_table(np.random.default_rng(n + M), n, M)
    g = T.grow(d, 10**6)
    assert g.n_nodes == n * n - 1 == T.max_tree_nodes(n)     # every leaf one cell
    for reconnect in (False, True):
        r = T.tree_from_growth(g, 10**6, reconnect=reconnect)
        np.testing.assert_array_equal(r.tree.to_policy(n), d.argmin(1))
        assert r.tree.exact_resolution == n
    np.testing.assert_allclose(g.distortion(), d.min(1).sum(), rtol=1e-12)


def test_growth_stops_at_one_cell_on_non_dyadic_grid(model10, vi10):
    V, pol = vi10[0].V, vi10[0].policy
    d = state_value_distortion(model10, V, pol)
    g = T.grow(d, 10**4)
    assert g.n_nodes == 127
    leaf_depths = np.concatenate([g.depth[g.child[:, s] < 0] + 1 for s in range(2)])
    assert set(leaf_depths) == {7}                # 2^-7 <= 1/100 < 2^-6


def test_split_costs_never_increase_for_nonnegative_distortion():
    d = random_table(np.random.default_rng(9), 12, 4, zero_at_best=True)
    g = T.grow(d, 120)
    cost = np.zeros(g.n_nodes)
    for p in range(g.n_nodes):
        for s in range(2):
            if g.child[p, s] >= 0:
                cost[g.child[p, s]] = g.costs[p, s]
    # A child's best sum is at most its parent's, so the largest queued sum never grows.
    assert np.all(np.diff(cost[1:]) <= 1e-12)
    assert g.n_nodes == 120


def test_growth_is_a_prefix_so_one_growth_serves_all_counts():
    d = random_table(np.random.default_rng(5), 10, 4)
    big = T.grow(d, 90)
    for k in (1, 7, 40, 90):
        np.testing.assert_array_equal(big.fields(k), T.grow(d, k).fields())
        assert big.distortion(k) == pytest.approx(T.grow(d, k).distortion())
    many = T.build_trees(d, [3, 30, 90])
    for r, k in zip(many, [3, 30, 90]):
        one = T.build_tree(d, k)
        np.testing.assert_array_equal(r.tree.fields, one.tree.fields)
        assert (r.n_nodes_grown, r.n_nodes_merged, r.n_leaves) == \
            (one.n_nodes_grown, one.n_nodes_merged, one.n_leaves)


def test_zero_cost_splits_keep_the_parent_action():
    # a_2 is optimal everywhere and a_0 too in the top-left quadrant: every split is a
    # tie there, and a child that took the lower index a_0 would leave nodes to keep.
    n = 8
    iy, ix = np.divmod(np.arange(n * n), n)
    d = np.ones((n * n, 3))
    d[:, 2] = 0.0
    d[(ix < n // 2) & (iy >= n // 2), 0] = 0.0
    r = T.build_tree(d, 30)
    assert r.n_nodes_grown == 30 and r.n_nodes == 1 and r.distortion == 0.0
    np.testing.assert_array_equal(r.tree.fields, [[2, 2]])     # the root is kept
    assert r.n_leaves == 2


# ----------------------------------------------------------------------------- coding
def test_field_width_by_hand():
    assert [T.field_bits(k, 4) for k in (1, 3, 4, 5, 172, 276, 612)] == [3, 3, 3, 4, 8, 9, 10]
    assert T.coding_bits(1, 4) == 6
    assert T.coding_bits(4, 4) == 24          # 4 + 4 = 8 values fit 3 bits exactly
    assert T.coding_bits(5, 4) == 40
    assert T.coding_bits(172, 4) == 2752      # Table 3.2
    assert T.coding_bits(612, 4) == 12240


HAND = [[4 + 1, 0],     # root: far half x >= 1/2 -> node 1, near half -> a_0
        [4 + 2, 1],     # node 1 = [1/2, 1) x [0, 1): far y >= 1/2 -> node 2, near -> a_1
        [2, 3]]         # node 2 = [1/2, 1)^2, a square: far x >= 3/4 -> a_2, near -> a_3


def test_hand_tree_coding_and_lookup():
    t = T.BinaryTreePolicy(HAND, 4)
    assert (t.n_nodes, t.field_bits, t.size_bits, t.n_leaves, t.max_depth) == (3, 3, 18, 4, 3)
    # Fields 5 0 6 1 2 3 at 3 bits, MSB first.
    assert "".join(map(str, t.to_bits())) == "101000110001010011"
    assert t.tobytes() == bytes([0b10100011, 0b00010100, 0b11000000])
    pts = [(0.2, 0.9, 0), (0.49, 0.1, 0), (0.5, 0.2, 1), (0.9, 0.49, 1), (0.6, 0.5, 3),
           (0.74, 0.99, 3), (0.75, 0.5, 2), (1.0, 1.0, 2), (-3.0, 7.0, 0)]
    x, y, a = map(np.array, zip(*pts))
    np.testing.assert_array_equal(t.lookup(x, y), a)
    assert int(t.lookup(0.8, 0.8)) == 2
    np.testing.assert_array_equal(t.to_policy(4).reshape(4, 4),
                                  [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 3, 2], [0, 0, 3, 2]])
    la = t.leaf_areas()
    np.testing.assert_allclose(sorted(zip(la["x0"], la["x1"], la["y0"], la["y1"], la["action"])),
                               sorted([(0, .5, 0, 1, 0), (.5, 1, 0, .5, 1), (.75, 1, .5, 1, 2),
                                       (.5, .75, .5, 1, 3)]))


def test_bytes_round_trip_and_size_is_bits_written():
    d = random_table(np.random.default_rng(11), 20, 4, zero_at_best=True)
    for k in (1, 10, 77, 300):
        t = T.build_tree(d, k).tree
        data = t.tobytes()
        bits = np.unpackbits(np.frombuffer(data, np.uint8))
        assert len(data) == -(-t.size_bits // 8)
        assert t.size_bits == 2 * t.n_nodes * t.field_bits == len(t.to_bits())
        assert not bits[t.size_bits:].any()                      # only zero padding
        np.testing.assert_array_equal(bits[:t.size_bits], t.to_bits())
        back = T.BinaryTreePolicy.frombytes(data, t.n_nodes, 4)
        np.testing.assert_array_equal(back.fields, t.fields)
        pts = np.random.default_rng(k).random((500, 2))
        np.testing.assert_array_equal(back.lookup(pts[:, 0], pts[:, 1]),
                                      t.lookup(pts[:, 0], pts[:, 1]))
        np.testing.assert_array_equal(
            t.lookup(pts[:, 0], pts[:, 1]),
            [ref_lookup(t.fields, 4, px, py) for px, py in pts])
    with pytest.raises(ValueError, match="bytes"):
        T.BinaryTreePolicy.frombytes(data + b"\0", t.n_nodes, 4)


def test_to_policy_reads_cell_centres_and_exact_resolution_is_lossless():
    d = random_table(np.random.default_rng(2), 20, 4, zero_at_best=True)
    t = T.build_tree(d, 200).tree
    c = (np.arange(20) + 0.5) / 20
    np.testing.assert_array_equal(t.to_policy(20),
                                  [ref_lookup(t.fields, 4, x, y) for y in c for x in c])
    ne = t.exact_resolution
    assert ne == 2 ** math.ceil(t.max_depth / 2)
    fine = t.to_policy(ne)
    rng = np.random.default_rng(0)
    pts = rng.random((4000, 2))
    cell = np.minimum((pts[:, 1] * ne).astype(int), ne - 1) * ne + \
        np.minimum((pts[:, 0] * ne).astype(int), ne - 1)
    np.testing.assert_array_equal(fine[cell], t.lookup(pts[:, 0], pts[:, 1]))
    la = t.leaf_areas()
    assert la["action"].size == t.n_leaves
    assert np.sum((la["x1"] - la["x0"]) * (la["y1"] - la["y0"])) == pytest.approx(1.0)
    np.testing.assert_array_equal(t.lookup((la["x0"] + la["x1"]) / 2, (la["y0"] + la["y1"]) / 2),
                                  la["action"])


def test_malformed_trees_are_rejected():
    with pytest.raises(ValueError, match="cycle"):
        T.BinaryTreePolicy([[4 + 1, 0], [4 + 0, 1]], 4)
    with pytest.raises(ValueError, match="not in"):
        T.BinaryTreePolicy([[6, 0]], 4)
    with pytest.raises(ValueError, match="reachable"):
        T.BinaryTreePolicy([[1, 0], [2, 3]], 4)
    with pytest.raises(ValueError, match="N_node"):
        T.BinaryTreePolicy(np.zeros((0, 2)), 4)


# ----------------------------------------------------------------------------- reduction
def test_reduction_by_hand():
    M = 4
    # Same action on both branches: node 1 becomes a leaf, then so does node 2 (cascade).
    r = T.reduce_tree([[M + 1, 2], [M + 2, 3], [3, 3]], M)
    np.testing.assert_array_equal(r.tree.fields, [[3, 2]])
    assert (r.n_before, r.n_after_merge, r.n_after_reconnect) == (3, 1, 1)
    # Fig. 3.15: two nodes with identical contents share one copy.
    r = T.reduce_tree([[M + 1, M + 2], [0, 1], [0, 1]], M)
    np.testing.assert_array_equal(r.tree.fields, [[M + 1, M + 1], [0, 1]])
    assert (r.n_after_merge, r.n_after_reconnect, r.tree.n_leaves) == (3, 2, 4)
    # Identical sub-trees of two levels.
    f = [[M + 1, M + 3], [M + 2, 2], [0, 1], [M + 4, 2], [0, 1]]
    r = T.reduce_tree(f, M)
    assert r.tree.n_nodes == 3 and r.tree.n_leaves == 6
    assert T.reduce_tree(f, M, reconnect=False).tree.n_nodes == 5
    # Identical contents at depths 1 and 2: shared although the areas differ in shape,
    # since a node's area comes from where it is reached, not from where it was grown.
    f = [[M + 1, M + 2], [0, 1], [M + 3, 3], [0, 1]]
    r = T.reduce_tree(f, M)
    np.testing.assert_array_equal(r.tree.fields, [[M + 1, M + 2], [0, 1], [M + 1, 3]])
    before = T.BinaryTreePolicy(f, M)
    np.testing.assert_array_equal(r.tree.to_policy(8), before.to_policy(8))
    assert r.tree.n_leaves == before.n_leaves == 5
    # A policy that collapses to one action keeps its root.
    r = T.reduce_tree([[M + 1, M + 2], [1, 1], [1, 1]], M)
    np.testing.assert_array_equal(r.tree.fields, [[1, 1]])


def _check_reduced(grown, k, M):
    before = T.BinaryTreePolicy(grown.fields(k), M)
    merged = T.tree_from_growth(grown, k, reconnect=False)
    final = T.tree_from_growth(grown, k)
    ne = before.exact_resolution
    want = before.to_policy(ne)
    for r in (merged, final):
        np.testing.assert_array_equal(r.tree.to_policy(ne), want)
    f = final.tree.fields
    # Nothing left to cut: no non-root node with one action twice, no two equal nodes.
    leafpair = (f[:, 0] < M) & (f[:, 0] == f[:, 1])
    assert not leafpair[1:].any()
    assert len({tuple(row) for row in f}) == f.shape[0]
    assert merged.tree.n_nodes == final.n_nodes_merged
    assert merged.tree.n_leaves == merged.n_nodes_merged + 1
    assert final.n_leaves == merged.tree.n_leaves             # sharing keeps the tree's leaves
    assert final.n_nodes <= final.n_nodes_merged <= final.n_nodes_grown == k
    return final


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.sampled_from([4, 5, 8, 16]), M=st.integers(2, 4),
       block=st.sampled_from([1, 2, 4]), frac=st.floats(0.05, 1.0))
def test_reduction_never_changes_the_policy(seed, n, M, block, frac):
    rng = np.random.default_rng(seed)
    if n % block:
        block = 1
    d, _ = blocky_table(rng, n, M, block)
    g = T.grow(d, 10**6)
    k = max(1, int(frac * g.n_nodes))
    _check_reduced(g, k, M)


def test_reduction_of_random_tables_keeps_the_policy():
    rng = np.random.default_rng(12)
    for n, M in [(9, 4), (16, 3), (20, 4)]:
        d = random_table(rng, n, M, zero_at_best=True)
        g = T.grow(d, 10**6)
        for k in (3, g.n_nodes // 3, g.n_nodes):
            _check_reduced(g, k, M)


def test_blocky_policy_is_recovered():
    rng = np.random.default_rng(1)
    d, pol = blocky_table(rng, 16, 4, 4)
    r = T.build_tree(d, 10**6)
    np.testing.assert_array_equal(r.tree.to_policy(16), pol)
    assert r.distortion == 0.0
    assert r.n_leaves <= 16                   # a 4 x 4 block pattern needs at most 16 leaves


def test_checkerboard_of_blocks_shares_sub_trees():
    """4 x 4 blocks of 4 x 4 cells, a_0 / a_1 alternating: the grown tree (255 nodes) cuts
    to the 15 nodes above the blocks (16 leaves), and those share down to 5: the root, one
    node per level 1 and 2, and the two columns [a_1 over a_0] and [a_0 over a_1]."""
    n, b = 16, 4
    iy, ix = np.divmod(np.arange(n * n), n)
    pol = (ix // b + iy // b) % 2
    d = np.where(np.arange(2)[None, :] == pol[:, None], 0.0, 1.0)
    r = T.build_tree(d, 10**6)
    assert (r.n_nodes_grown, r.n_nodes_merged, r.n_leaves, r.n_nodes) == (255, 15, 16, 5)
    np.testing.assert_array_equal(r.tree.to_policy(n), pol)
    m = r.tree.memory()
    assert (m.size_bits, m.action_bits) == (2 * 5 * 3, 16)


# ----------------------------------------------------------------------------- Table 3.2
def test_table3_2_rows_from_counts():
    a = T.thesis_memory(172, 277, 4)
    assert (a.size_bits, a.action_bits, round(a.action_percent, 1)) == (2752, 554, 20.1)
    b = T.thesis_memory(612, 1913, 4)
    assert (b.size_bits, b.action_bits, round(b.action_percent, 1)) == (12240, 3826, 31.3)
    # Discussion (l. 1401): without reconnection (276 nodes) the structure roughly doubles.
    no_share = T.thesis_memory(276, 277, 4)
    assert no_share.size_bits == 4968
    assert no_share.structure_bits / a.structure_bits == pytest.approx(2.0, abs=0.02)
    assert a.as_row()["action_percent"] == 20.1


def test_memory_breakdown_adds_up():
    d = random_table(np.random.default_rng(8), 20, 4, zero_at_best=True)
    for k in (5, 60, 399):
        for reconnect in (False, True):
            t = T.build_tree(d, k, reconnect=reconnect).tree
            m = T.memory_breakdown(t)
            assert m.action_bits + m.structure_bits == m.size_bits == t.size_bits
            assert m.action_bits == 2 * t.n_leaves
            assert m.leaf_fields + m.pointer_fields == 2 * t.n_nodes
            assert m.pointer_fields >= t.n_nodes - 1        # every node but the root is pointed to
            if not reconnect:                               # a tree: each leaf is one field
                assert (m.leaf_fields, m.pointer_fields) == (t.n_leaves, t.n_nodes - 1)
            assert t.memory() == m


def test_thesis_node_counts():
    assert T.thesis_node_counts(300) == [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 20, 30, 40, 50, 60,
                                         70, 80, 90, 100, 200, 300]
    assert T.thesis_node_counts(2000, lower=500) == [500, 600, 700, 800, 900, 1000, 2000]


# ----------------------------------------------------------------------------- puddle world
def test_full_tree_reproduces_the_value_iteration_map_on_a_dyadic_grid():
    n = 16
    model = puddle.build_model(n)
    vi = dp.value_iteration(model, theta=1e-10)
    d = state_value_distortion(model, vi.V, vi.policy)
    r = T.build_tree(d, 10**6)
    got = r.tree.to_policy(n)
    assert r.n_nodes_grown == n * n - 1
    # An optimal action everywhere; d has ties at rounding level (1e-15) that the tree
    # may break the other way, so compare with the map where its best action is clear.
    assert np.all(d[np.arange(n * n), got] <= 1e-12)
    clear = np.sort(d, axis=1)[:, 1] > 1e-9
    assert clear.sum() > 0.9 * n * n
    np.testing.assert_array_equal(got[clear], vi.policy[clear])
    assert r.distortion == pytest.approx(0.0, abs=1e-9)


def test_puddle_trees_keep_their_policy_through_the_cuts(model20, vi20):
    d = state_value_distortion(model20, vi20[0].V, vi20[0].policy)
    g = T.grow(d, 10**6)
    assert g.n_nodes == 511
    for k in (10, 100, 300, 511):
        r = _check_reduced(g, k, M4)
        assert r.tree.size_bits == T.coding_bits(r.n_nodes, M4)


# ----------------------------------------------------------------------------- thesis scale
@pytest.mark.slow
def test_thesis_scale_tree_a():
    """Fig. 3.16(a): N = 400^2, 300 nodes grown -> 276 -> 172 nodes, 277 leaves (l. 1328).

    This implementation gives 300 -> 277 -> 171 nodes and 278 leaves (2,736 bits). Grown
    to 2,000 nodes it gives 1,569 -> 634 nodes and 1,570 leaves, against the thesis's
    1,912 -> 612 and 1,913 (Table 3.2). In the continuous world (200^2 starts) the
    2,000-node tree is within 0.05 step of the N = 400^2 map; the 300-node one strands
    about 1 % of the starts at the left wall (-J ~ 31), which the thesis does not report."""
    n = 400
    model = puddle.build_model(n)
    vi = dp.value_iteration(model, theta=1e-10)
    d = state_value_distortion(model, vi.V, vi.policy)
    a, b = T.build_trees(d, [300, 2000])
    assert a.n_nodes_grown == 300
    assert abs(a.n_nodes_merged - 276) <= 10
    assert abs(a.n_nodes - 172) <= 10 and abs(a.n_leaves - 277) <= 10
    assert abs(a.tree.size_bits - 2752) <= 200
    assert 550 <= b.n_nodes <= 700 and 1400 <= b.n_leaves <= 2000
    from vqmdp.sim import puddle as sim
    starts = sim.start_points(200)
    ne = b.tree.exact_resolution
    assert ne == 512
    tree_j = sim.evaluate(b.tree.to_policy(ne), ne, starts=starts, seed=7).summary()
    map_j = sim.evaluate(vi.policy, n, starts=starts, seed=7).summary()
    assert tree_j["capped_runs"] == 0
    assert abs(tree_j["minus_J_steps"] - map_j["minus_J_steps"]) < 0.05
