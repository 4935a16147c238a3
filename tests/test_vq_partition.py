"""vqmdp.vq.partition: partitioned VQ maps of Sec. 4.3.4 (kappa, iota, Eq. 4.14).

Slabs and local indices are checked against numpy's own unravel / ravel_multi_index on the
slab's shape; sizes against Eq. 4.14 and Eq. 2.2 written out per slab.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from vq_reference import map_distortion, ref_pnn
from vqmdp.samap import StateActionMap
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.multilayer import QuantisedTable, layered_vqmap
from vqmdp.vq.partition import Partition, PartitionedMap, partitioned_vq
from vqmdp.vq.vqmap import VQMap


def divisors(s):
    return [d for d in range(1, s + 1) if s % d == 0]


def ceil_log2(k):
    return math.ceil(math.log2(k)) if k > 1 else 0


# ----------------------------------------------------------------------------- references
def ref_slab_and_local(shape, axis, cuts, i):
    """(kappa(i), iota(i)) by hand: the slab is the interval of the axis coordinate, the
    local index the coordinates with that axis shifted, raveled in the slab's shape."""
    bounds = [0, *cuts, shape[axis]]
    coords = list(np.unravel_index(i, shape))
    c = int(coords[axis])
    j = next(k for k in range(len(bounds) - 1) if bounds[k] <= c < bounds[k + 1])
    coords[axis] = c - bounds[j]
    local_shape = list(shape)
    local_shape[axis] = bounds[j + 1] - bounds[j]
    return j, int(np.ravel_multi_index(tuple(int(x) for x in coords), tuple(local_shape))), \
        tuple(local_shape)


def ref_submap_policy(sub):
    """The actions a sub-map stands for, by its own whole-map method."""
    if isinstance(sub, StateActionMap):
        return sub.actions
    if isinstance(sub, VQMap):
        return sub.to_policy()
    if isinstance(sub, QuantisedTable):
        return sub.to_array().ravel()
    return sub.to_policy()


def eq_4_14_bits(sub, M):
    """Eq. 4.14's term for a VQ sub-map, Eq. 2.2 for a plain one, the sum for a nested map."""
    if isinstance(sub, VQMap):
        b = sub.blocking
        return b.n_vectors * ceil_log2(sub.n_codewords) + b.n_elements * sub.n_codewords * ceil_log2(M)
    if isinstance(sub, StateActionMap):
        return sub.n_states * ceil_log2(M)
    return sum(eq_4_14_bits(s, M) for s in sub.submaps)


# ----------------------------------------------------------------------------- strategies
@st.composite
def partitions(draw, ndims=(2, 3)):
    ndim = draw(st.sampled_from(ndims))
    top = 8 if ndim == 2 else 5
    shape = tuple(draw(st.lists(st.integers(1, top), min_size=ndim, max_size=ndim)))
    axis = draw(st.integers(0, ndim - 1))
    inner = list(range(1, shape[axis]))
    cuts = tuple(sorted(draw(st.sets(st.sampled_from(inner), max_size=len(inner)))
                        if inner else ()))
    return Partition(shape, axis, cuts)


def random_submap(rng, shape, M, kind):
    n = int(np.prod(shape))
    if kind == "plain":
        return StateActionMap(rng.integers(0, M, n), M)
    widths = tuple(int(rng.choice(divisors(s))) for s in shape)
    b = Blocking(shape, widths)
    Nc = int(rng.integers(1, b.n_vectors + 1))
    m = VQMap(rng.integers(0, Nc, b.n_vectors), rng.integers(0, M, (Nc, b.n_elements)), b, M)
    return layered_vqmap(m, 2) if kind == "dlvq" else m


# ----------------------------------------------------------------------------- kappa, iota
@settings(max_examples=150, deadline=None)
@given(partitions())
def test_kappa_iota_states_are_a_bijection(p):
    N = p.n_states
    i = np.arange(N)
    kappa, iota = p.kappa(i), p.iota(i)
    assert p.n_parts == len(p.cuts) + 1
    assert_array_equal(p.bounds, [0, *p.cuts, p.shape[p.axis]])
    seen = np.zeros(N, dtype=int)
    for j in range(p.n_parts):
        shape_j = p.part_shape(j)
        assert shape_j[:p.axis] == p.shape[:p.axis] and shape_j[p.axis + 1:] == p.shape[p.axis + 1:]
        assert shape_j[p.axis] == p.bounds[j + 1] - p.bounds[j]
        states = p.states(j)
        assert states.shape == (int(np.prod(shape_j)),)
        # states(j) lists slab j in local-index order: iota inverts it
        assert_array_equal(kappa[states], j)
        assert_array_equal(iota[states], np.arange(states.size))
        seen[states] += 1
    assert_array_equal(seen, 1)                             # the slabs cover S exactly once
    # (kappa, iota) is injective onto the pairs (slab, local index)
    assert len(set(zip(kappa.tolist(), iota.tolist()))) == N
    assert sum(int(np.prod(p.part_shape(j))) for j in range(p.n_parts)) == N
    for s in range(N):
        j, local, shape_j = ref_slab_and_local(p.shape, p.axis, p.cuts, s)
        assert kappa[s] == j and iota[s] == local
        assert p.part_shape(j) == shape_j
        assert int(p.kappa(s)) == j and int(p.iota(s)) == local     # scalar indices too


def test_kappa_iota_hand_example():
    """A 3 x 4 grid cut along x before 1 and 3: slabs x in [0,1), [1,3), [3,4)."""
    p = Partition((3, 4), 1, (1, 3))
    grid = np.arange(12).reshape(3, 4)
    assert [p.part_shape(j) for j in range(3)] == [(3, 1), (3, 2), (3, 1)]
    assert_array_equal(p.states(0), [0, 4, 8])
    assert_array_equal(p.states(1), [1, 2, 5, 6, 9, 10])
    assert_array_equal(p.states(2), [3, 7, 11])
    assert_array_equal(p.kappa(grid), [[0, 1, 1, 2]] * 3)
    assert_array_equal(p.iota(grid), [[0, 0, 1, 0], [1, 2, 3, 1], [2, 4, 5, 2]])
    q = Partition((3, 4), 0, (2,))                          # rows {0, 1} and {2}
    assert_array_equal(q.states(0), np.arange(8))
    assert_array_equal(q.iota(np.arange(12)), [0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3])


def test_partition_even():
    p = Partition.even((6, 4, 2), 0, 3)
    assert p.cuts == (2, 4) and p.n_parts == 3
    assert [p.part_shape(j) for j in range(3)] == [(2, 4, 2)] * 3
    assert Partition.even((6, 4), 1, 1).cuts == ()
    assert Partition.even((6, 4), 1, 4).cuts == (1, 2, 3)
    assert Partition.even((6, 4), 0, 6).cuts == (1, 2, 3, 4, 5)
    assert Partition.even([6, 4], 1, 2) == Partition((6, 4), 1, (2,))
    with pytest.raises(ValueError, match="4 slabs do not divide the 6 cells of axis 0"):
        Partition.even((6, 4), 0, 4)
    with pytest.raises(ValueError, match="do not divide"):
        Partition.even((6, 4), 0, 0)
    with pytest.raises(ValueError, match="not an axis"):
        Partition.even((6, 4), -1, 2)


def test_partition_even_bad_axis_is_value_error():
    with pytest.raises(ValueError, match="not an axis"):
        Partition.even((6, 4), 2, 2)


@pytest.mark.parametrize("axis, cuts, match", [
    (2, (), "axis 2 is not an axis of a 2-D grid"),
    (-1, (), "axis -1 is not an axis"),
    (1, (0,), "must increase strictly"),
    (1, (5,), "must increase strictly inside 1..4"),
    (1, (6,), "must increase strictly"),
    (1, (3, 2), "must increase strictly"),
    (1, (2, 2), "must increase strictly"),
    (0, (-1,), "must increase strictly"),
])
def test_invalid_partitions(axis, cuts, match):
    with pytest.raises(ValueError, match=match):
        Partition((3, 5), axis, cuts)


def test_partition_range_errors():
    p = Partition((3, 5), 1, (2,))
    assert p.to_dict() == {"shape": [3, 5], "axis": 1, "cuts": [2]}
    with pytest.raises(ValueError, match=r"slab 2 is not in 0\.\.1"):
        p.states(2)
    with pytest.raises(ValueError, match=r"slab -1 is not in 0\.\.1"):
        p.states(-1)
    with pytest.raises(ValueError, match=r"outside 0\.\.14"):
        p.kappa(15)
    with pytest.raises(ValueError, match=r"outside 0\.\.14"):
        p.iota(-1)


def test_part_shape_out_of_range_is_value_error():
    p = Partition((3, 5), 1, (2,))
    for j in (-1, 2):
        with pytest.raises(ValueError):
            p.part_shape(j)


# ----------------------------------------------------------------------------- PartitionedMap
@settings(max_examples=100, deadline=None)
@given(partitions(), st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_partitioned_map_lookup_and_size(p, M, seed):
    rng = np.random.default_rng(seed)
    kinds = [rng.choice(["plain", "vq", "dlvq"]) for _ in range(p.n_parts)]
    subs = [random_submap(rng, p.part_shape(j), M, k) for j, k in enumerate(kinds)]
    pm = PartitionedMap(p, subs)
    N = p.n_states
    policy = pm.to_policy()
    # pi(i) = pi_kappa(i)(iota(i)), with kappa and iota by hand
    expect = np.empty(N, dtype=np.int64)
    for s in range(N):
        j, local, _ = ref_slab_and_local(p.shape, p.axis, p.cuts, s)
        expect[s] = ref_submap_policy(subs[j])[local]
    assert_array_equal(policy, expect)
    assert_array_equal(pm.lookup(np.arange(N)), expect)
    assert_array_equal(pm.lookup(np.arange(N).reshape(p.shape)), expect.reshape(p.shape))
    assert pm.lookup(np.array([], dtype=int)).shape == (0,)
    for s in {0, N // 2, N - 1}:
        assert pm.lookup(s) == expect[s]
    assert pm.n_states == N
    assert pm.size_bits == sum(s.size_bits for s in subs)
    vq_and_plain = sum(eq_4_14_bits(s, M) for s, k in zip(subs, kinds) if k != "dlvq")
    assert pm.size_bits == vq_and_plain + sum(s.size_bits for s, k in zip(subs, kinds) if k == "dlvq")


@settings(max_examples=60, deadline=None)
@given(partitions(ndims=(2,)), st.integers(2, 5), st.integers(0, 2**32 - 1))
def test_eq_4_14_vq_submaps(p, M, seed):
    rng = np.random.default_rng(seed)
    subs = [random_submap(rng, p.part_shape(j), M, "vq") for j in range(p.n_parts)]
    pm = PartitionedMap(p, subs)
    L = 0
    for sub in subs:
        Nnu, Neps, Nc = sub.blocking.n_vectors, sub.blocking.n_elements, sub.n_codewords
        L += Nnu * ceil_log2(Nc) + Neps * Nc * ceil_log2(M)
    assert pm.size_bits == L


def test_eq_4_14_hand_example():
    """8 x 8 grid, two slabs of 4 rows: slab 0 as a VQ map of 4 horizontal vectors and 3
    codewords (4 x 2 + 8 x 3 x 2 = 56 bit), slab 1 plain (32 x 2 = 64 bit): 120 bit."""
    p = Partition.even((8, 8), 0, 2)
    b = Blocking.horizontal((4, 8))
    vq = VQMap([0, 1, 2, 1], np.arange(24).reshape(3, 8) % 4, b, 4)
    plain = StateActionMap(np.arange(32) % 4, 4)
    pm = PartitionedMap(p, [vq, plain])
    assert vq.size_bits == 56 and plain.size_bits == 64
    assert pm.size_bits == 120
    pol = pm.to_policy().reshape(8, 8)
    assert_array_equal(pol[:4].ravel(), vq.to_policy())
    assert_array_equal(pol[4:].ravel(), np.arange(32) % 4)


def test_nested_partitioned_map():
    """A 6 x 6 grid cut along y into rows [0,2) and [2,6); the second slab cut again along x
    into x in [0,3) and [3,6), each sub-sub-map a VQ map of its own."""
    rng = np.random.default_rng(7)
    M = 4
    outer = Partition((6, 6), 0, (2,))
    inner = Partition(outer.part_shape(1), 1, (3,))
    assert inner.part_shape(0) == inner.part_shape(1) == (4, 3)
    a = StateActionMap(rng.integers(0, M, 12), M)
    b0 = VQMap(rng.integers(0, 2, 4), rng.integers(0, M, (2, 3)), Blocking((4, 3), (1, 3)), M)
    b1 = VQMap(rng.integers(0, 3, 2), rng.integers(0, M, (3, 6)), Blocking((4, 3), (2, 3)), M)
    nested = PartitionedMap(inner, [b0, b1])
    pm = PartitionedMap(outer, [a, nested])
    grid = pm.to_policy().reshape(6, 6)
    assert_array_equal(grid[:2].ravel(), a.actions)
    assert_array_equal(grid[2:, :3].ravel(), b0.to_policy())
    assert_array_equal(grid[2:, 3:].ravel(), b1.to_policy())
    assert_array_equal(pm.lookup(np.arange(36)), grid.ravel())
    assert pm.size_bits == 12 * 2 + (4 * 1 + 3 * 2 * 2) + (2 * 2 + 6 * 3 * 2) == 80
    assert pm.size_bits == eq_4_14_bits(pm, M)


def test_partitioned_map_validation():
    p = Partition((4, 4), 0, (1,))
    with pytest.raises(ValueError, match="2 slabs need as many sub-maps, got 1"):
        PartitionedMap(p, [StateActionMap(np.zeros(16, dtype=int), 2)])
    with pytest.raises(ValueError, match="sub-map 1 has 4 states, slab 1 has 12"):
        PartitionedMap(p, [StateActionMap(np.zeros(4, dtype=int), 2),
                           StateActionMap(np.zeros(4, dtype=int), 2)])
    pm = PartitionedMap(p, [StateActionMap(np.zeros(4, dtype=int), 2),
                            StateActionMap(np.ones(12, dtype=int), 2)])
    with pytest.raises(ValueError, match="outside"):
        pm.lookup(16)


# ----------------------------------------------------------------------------- partitioned_vq
def random_problem(rng, shape, M, n_kinds):
    """A policy drawn from a few row patterns, and a distortion with its unique minimum at
    the policy's action (0 there, in (0.1, 1.1) elsewhere), so that lossless VQ exists."""
    N = int(np.prod(shape))
    rows = rng.integers(0, M, size=(n_kinds, shape[-1]))
    policy = rows[rng.integers(0, n_kinds, size=N // shape[-1])].ravel()
    d = 0.1 + rng.random((N, M))
    d[np.arange(N), policy] = 0.0
    return d, policy


def distinct_vectors(policy, b):
    return len({tuple(v) for v in policy[b.state_table()]})


@settings(max_examples=30, deadline=None)
@given(partitions(ndims=(2, 3)), st.integers(2, 4), st.integers(0, 2**32 - 1))
def test_partitioned_vq_lossless_with_enough_codewords(p, M, seed):
    rng = np.random.default_rng(seed)
    d, policy = random_problem(rng, p.shape, M, int(rng.integers(1, 4)))
    widths, ncw, expect_bits = [], [], 0
    for j in range(p.n_parts):
        shape_j = p.part_shape(j)
        w = tuple(int(rng.choice(divisors(s))) for s in shape_j)
        b = Blocking(shape_j, w)
        K = distinct_vectors(policy[p.states(j)], b)
        widths.append(w)
        ncw.append(K)
        if np.unique(policy[p.states(j)]).size == 1:
            expect_bits += ceil_log2(M)
        else:
            expect_bits += b.n_vectors * ceil_log2(K) + b.n_elements * K * ceil_log2(M)
    pm = partitioned_vq(d, policy, p, widths, ncw, M, lloyd_max_iterations=20)
    assert_array_equal(pm.to_policy(), policy)
    assert_array_equal(pm.lookup(np.arange(p.n_states)), policy)
    assert pm.size_bits == expect_bits
    for j, sub in enumerate(pm.submaps):
        assert isinstance(sub, VQMap)
        if np.unique(policy[p.states(j)]).size > 1:
            assert sub.blocking == Blocking(p.part_shape(j), widths[j])
            assert sub.n_codewords == ncw[j]


def test_partitioned_vq_puddle_map(vi10):
    """The n = 10 puddle-world policy, difference-count distortion (Eq. 7.1, unique minimum
    at pi(s)), cut along x at 5 and blocked per slab by its rows (w_x = 5, w_y = 1)."""
    res = vi10[0]
    policy = np.asarray(res.policy, dtype=np.int64)
    M = 4
    d = vqd.difference_count_distortion(policy, M)
    p = Partition.even((10, 10), 1, 2)
    widths = [(1, 5), (1, 5)]
    rows = [policy[p.states(j)].reshape(10, 5) for j in range(2)]
    K = [len({tuple(r) for r in rows[j]}) for j in range(2)]
    assert all(k > 1 for k in K)
    pm = partitioned_vq(d, policy, p, widths, K, M)
    assert_array_equal(pm.to_policy(), policy)
    assert pm.size_bits == sum(10 * ceil_log2(k) + 5 * k * 2 for k in K)
    # fewer codewords: still a consistent map of Eq. 4.14's size, its distortion no more
    # than PNN's (Fig. 3.8 by hand) on each slab since Lloyd never raises the total
    small = [max(1, k - 2) for k in K]
    pm = partitioned_vq(d, policy, p, widths, small, M)
    assert_array_equal(pm.lookup(np.arange(100)), pm.to_policy())
    assert pm.size_bits == sum(10 * ceil_log2(k) + 5 * k * 2 for k in small)
    for j, sub in enumerate(pm.submaps):
        b = Blocking((10, 5), (1, 5))
        table = b.vectors(d[p.states(j)])
        pnn_total = ref_pnn(table)[small[j]][2]
        got = map_distortion(d[p.states(j)], sub.to_policy())
        assert got <= pnn_total + 1e-9
    # the same cut along y: slabs of 5 rows, each plain (None) -> the map itself, 200 bit
    q = Partition.even((10, 10), 0, 2)
    plain = partitioned_vq(d, policy, q, [(1, 10), (1, 10)], [None, None], M)
    assert_array_equal(plain.to_policy(), policy)
    assert all(np.unique(policy[q.states(j)]).size > 1 for j in range(2))
    assert all(isinstance(s, StateActionMap) for s in plain.submaps)
    assert plain.size_bits == 100 * 2


def test_single_action_slab_costs_one_action():
    """Columns x in [0, 2) all a3, the rest varied: slab 0 is one codeword of one cell,
    ceil(log2 M) bit, whatever its widths or n_codewords (None included)."""
    rng = np.random.default_rng(3)
    M = 5
    policy = rng.integers(0, M, size=(4, 6))
    policy[:, :2] = 3
    policy = policy.ravel()
    d = 0.1 + rng.random((24, M))
    d[np.arange(24), policy] = 0.0
    p = Partition((4, 6), 1, (2,))
    for ncw0 in (None, 1, 4):
        pm = partitioned_vq(d, policy, p, [(2, 2), (1, 4)], [ncw0, None], M)
        sub0, sub1 = pm.submaps
        assert isinstance(sub0, VQMap) and sub0.size_bits == ceil_log2(M) == 3
        assert sub0.n_codewords == 1 and sub0.blocking.n_elements == 1
        assert_array_equal(sub0.to_policy(), np.full(8, 3))
        assert isinstance(sub1, StateActionMap)                 # None: kept plain, exact
        assert_array_equal(sub1.actions, policy[p.states(1)])
        assert pm.size_bits == 3 + 16 * 3
        assert_array_equal(pm.to_policy(), policy)
    # M = 1: one action everywhere costs nothing
    one = partitioned_vq(np.zeros((24, 1)), np.zeros(24, dtype=int), p, [(1, 1), (1, 1)],
                         [2, None], 1)
    assert one.size_bits == 0
    assert_array_equal(one.to_policy(), np.zeros(24))


def test_partitioned_vq_layered_and_nested_submaps():
    """partitioned_vq's VQ sub-maps compressed again to DLVQ tables, and one of them
    replaced by a partitioned map of its slab: the whole still reads the same actions."""
    rng = np.random.default_rng(11)
    M = 4
    d, policy = random_problem(rng, (8, 6), M, 2)
    p = Partition.even((8, 6), 0, 2)
    pm = partitioned_vq(d, policy, p, [(1, 6), (2, 3)], [2, 8], M)
    assert_array_equal(pm.to_policy(), policy)
    layered = PartitionedMap(p, [layered_vqmap(s, 2) for s in pm.submaps])
    assert_array_equal(layered.lookup(np.arange(48)), policy)
    assert layered.size_bits <= pm.size_bits
    inner = Partition(p.part_shape(1), 1, (3,))
    sub = partitioned_vq(d[p.states(1)], policy[p.states(1)], inner, [(1, 3), (1, 3)],
                         [None, 4], M)
    nested = PartitionedMap(p, [pm.submaps[0], sub])
    assert_array_equal(nested.to_policy(), policy)
    assert_array_equal(nested.lookup(np.arange(48)), policy)
    assert nested.size_bits == pm.submaps[0].size_bits + sub.submaps[0].size_bits \
        + sub.submaps[1].size_bits


def test_partitioned_vq_validation():
    p = Partition((4, 4), 0, (2,))
    d, pol = np.zeros((16, 3)), np.zeros(16, dtype=int)
    with pytest.raises(ValueError, match=r"need distortion \(16, 3\)"):
        partitioned_vq(d[:15], pol, p, [(1, 4)] * 2, [1, 1], 3)
    with pytest.raises(ValueError, match=r"need distortion \(16, 4\)"):
        partitioned_vq(d, pol, p, [(1, 4)] * 2, [1, 1], 4)
    with pytest.raises(ValueError, match="each of 2 slabs"):
        partitioned_vq(d, pol, p, [(1, 4)], [1, 1], 3)
    with pytest.raises(ValueError, match="each of 2 slabs"):
        partitioned_vq(d, pol, p, [(1, 4)] * 2, [1], 3)
    pol = np.arange(16) % 3
    with pytest.raises(ValueError, match="does not divide"):
        partitioned_vq(d, pol, p, [(1, 3), (1, 4)], [1, 1], 3)
