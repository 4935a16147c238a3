"""vqmdp.vq.multilayer: multi-layered (DLVQ) maps of Sec. 4.3.1-4.3.2.

Sizes are checked against counts written here from Eq. 4.9-4.13 (distinct vectors counted as
sets of tuples, every vector length tried for a quantisation table, columns for a codebook),
not against the library's own arithmetic.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from vqmdp.vq.blocking import Blocking
from vqmdp.vq.multilayer import (PlainTable, QuantisedTable, codebook_blocking, compress_table,
                                 from_vqmap, frombytes, layered_vqmap, quantisation_table_blockings,
                                 quantise_losslessly, to_bits, tobytes)
from vqmdp.vq.vqmap import VQMap


def divisors(s):
    return [d for d in range(1, s + 1) if s % d == 0]


def ceil_log2(k):
    return math.ceil(math.log2(k)) if k > 1 else 0


# ----------------------------------------------------------------------------- references
def distinct_in_order(vectors):
    """Distinct tuples in order of first appearance, and each vector's index among them."""
    seen, index = {}, []
    for v in vectors:
        index.append(seen.setdefault(tuple(int(x) for x in v), len(seen)))
    return list(seen), index


def ref_omega_dlvq_bits(omega, n_codewords):
    """Eq. 4.9 over every length l dividing N_v (Eq. 4.12), min with the plain table:
    (N_v / l) ceil(log2 K_l) + K_l l ceil(log2 N_c), K_l the number of distinct chunks."""
    omega = [int(x) for x in omega]
    Nv = len(omega)
    best = Nv * ceil_log2(n_codewords)
    for l in divisors(Nv):
        chunks = {tuple(omega[k:k + l]) for k in range(0, Nv, l)}
        K = len(chunks)
        best = min(best, (Nv // l) * ceil_log2(K) + K * l * ceil_log2(n_codewords))
    return best


def ref_codebook_dlvq_bits(codebook, n_actions):
    """Eq. 4.10 with Eq. 4.13 (each of the N_eps columns one vector of N_c elements)."""
    codebook = np.asarray(codebook)
    Nc, Neps = codebook.shape
    K = len({tuple(codebook[:, e]) for e in range(Neps)})
    return min(Nc * Neps * ceil_log2(n_actions),
               Neps * ceil_log2(K) + K * Nc * ceil_log2(n_actions))


def ref_best_bits(values, n_symbols, role, depth):
    """Smallest size of a table with up to ``depth`` layers of lossless VQ (Sec. 4.3.2),
    every table of a decomposition recursively compressed the same way."""
    values = np.asarray(values)
    best = values.size * ceil_log2(n_symbols)
    if depth == 0:
        return best
    if role == "quantisation":
        flat = values.ravel()
        cuts = [[flat[k:k + l] for k in range(0, flat.size, l)] for l in divisors(flat.size)]
    else:
        cuts = [[values[:, e] for e in range(values.shape[1])]]
    for vectors in cuts:
        words, index = distinct_in_order(vectors)
        size = (ref_best_bits(np.array(index), len(words), "quantisation", depth - 1)
                + ref_best_bits(np.array(words), n_symbols, "codebook", depth - 1))
        best = min(best, size)
    return best


# ----------------------------------------------------------------------------- strategies
@st.composite
def vq_maps(draw):
    """Random VQ maps on small 1-3-D grids; omega and codebook are sometimes drawn from few
    distinct values or tiled patterns so that the lossless layers have something to find."""
    ndim = draw(st.integers(1, 3))
    top = {1: 36, 2: 12, 3: 4}[ndim]
    shape = tuple(draw(st.lists(st.integers(1, top), min_size=ndim, max_size=ndim)))
    widths = tuple(draw(st.sampled_from(divisors(s))) for s in shape)
    b = Blocking(shape, widths)
    Nc = draw(st.integers(1, min(b.n_vectors, 9)))
    M = draw(st.integers(1, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    style = draw(st.sampled_from(["random", "few", "tiled"]))
    if style == "random":
        omega = rng.integers(0, Nc, size=b.n_vectors)
        codebook = rng.integers(0, M, size=(Nc, b.n_elements))
    elif style == "few":
        omega = rng.choice(rng.integers(0, Nc, size=2), size=b.n_vectors)
        columns = rng.integers(0, M, size=(Nc, 2))
        codebook = columns[:, rng.integers(0, 2, size=b.n_elements)]
    else:
        period = draw(st.sampled_from(divisors(b.n_vectors)))
        omega = np.tile(rng.integers(0, Nc, size=period), b.n_vectors // period)
        codebook = rng.integers(0, M, size=(Nc, b.n_elements))
        codebook[:, 1::2] = codebook[:, :1]
    return VQMap(omega, codebook, b, M)


# ----------------------------------------------------------------------------- Fig. 4.13
def fig_4_13_codebook():
    """3 codewords x 20 elements over M = 4 whose 20 columns hold exactly 7 distinct vectors."""
    kinds = np.array([[0, 0, 0], [1, 2, 3], [3, 3, 0], [2, 0, 1], [0, 1, 1], [3, 2, 1],
                      [1, 1, 2]])
    which = [0, 0, 1, 1, 2, 0, 3, 3, 4, 5, 6, 0, 1, 2, 2, 3, 4, 5, 6, 6]
    return kinds[which].T.copy(), kinds, which


def test_fig_4_13_codebook_is_102_bits():
    cb, kinds, which = fig_4_13_codebook()
    assert cb.shape == (3, 20)
    assert len({tuple(cb[:, e]) for e in range(20)}) == 7
    plain = PlainTable(cb, 4)
    assert plain.size_bits == 120                                # 3 x 20 x 2 bit
    out = compress_table(plain, "codebook", 1)
    assert isinstance(out, QuantisedTable)
    assert out.size_bits == 20 * 3 + 7 * 3 * 2 == 102             # 60 + 42 bit
    assert out.omega.size_bits == 60 and out.codebook.size_bits == 42
    assert out.blocking == Blocking((3, 20), (3, 1))              # Eq. 4.13: the columns
    assert out.omega.shape == (20,) and out.omega.n_symbols == 7
    assert out.codebook.shape == (7, 3) and out.codebook.n_symbols == 4
    # lossless VQ keeps the distinct columns in order of first appearance
    assert_array_equal(out.omega.to_array(), which)
    assert_array_equal(out.codebook.to_array(), kinds)
    assert_array_equal(out.to_array(), cb)
    assert_array_equal(out.lookup(np.arange(60)), cb.ravel())
    assert out.n_layers == 1 and out.n_symbols == 4 and out.n_codewords == 7


def test_fig_4_13_inside_a_dlvq_map():
    """The same codebook as the codebook of a VQ map: the DLVQ map stores it in 102 bits."""
    cb, _, _ = fig_4_13_codebook()
    b = Blocking((6, 20), (1, 20))                                 # 6 horizontal vectors
    omega = np.array([0, 1, 2, 2, 1, 0])
    m = VQMap(omega, cb, b, 4)
    assert m.size_bits == 6 * 2 + 120
    t = layered_vqmap(m, 2)
    assert t.codebook.size_bits == 102
    assert t.omega.size_bits == ref_omega_dlvq_bits(omega, 3) == 12   # nothing to gain
    assert isinstance(t.omega, PlainTable)
    assert t.size_bits == 114
    assert_array_equal(t.to_array().ravel(), m.to_policy())


# ----------------------------------------------------------------------------- Eq. 4.9-4.13
def test_blockings_eq_4_12_and_4_13():
    assert [bl.widths for bl in quantisation_table_blockings(12)] == [(1,), (2,), (3,), (4,), (6,), (12,)]
    assert all(bl.shape == (12,) for bl in quantisation_table_blockings(12))
    assert [bl.widths for bl in quantisation_table_blockings(7)] == [(1,), (7,)]   # prime N_v
    b = codebook_blocking(3, 5)
    assert b.shape == (3, 5) and b.n_vectors == 5 and b.n_elements == 3
    # nu_c(i_c, i_eps) = i_eps, eps_c(i_c, i_eps) = i_c
    ic, ie = np.meshgrid(np.arange(3), np.arange(5), indexing="ij")
    flat = (ic * 5 + ie).ravel()
    assert_array_equal(b.nu(flat), ie.ravel())
    assert_array_equal(b.epsilon(flat), ic.ravel())


def test_dlvq_hand_example():
    """omega = (0 1 0 1 0 1 0 1 2 2 2 2), N_c = 3: plain 24 bit; l = 2 gives the chunks
    {01, 22}: 6 x 1 + 2 x 2 x 2 = 14 bit; l = 4: {0101, 2222}: 3 x 1 + 2 x 4 x 2 = 19;
    l = 1: 12 x 2 + 3 x 2 = 30; l = 3: {010, 101, 222}: 4 x 2 + 3 x 3 x 2 = 26."""
    omega = np.array([0, 1, 0, 1, 0, 1, 0, 1, 2, 2, 2, 2])
    t = compress_table(PlainTable(omega, 3), "quantisation", 1)
    assert t.size_bits == 14 == ref_omega_dlvq_bits(omega, 3)
    assert t.blocking == Blocking((12,), (2,))
    assert_array_equal(t.omega.to_array(), [0, 0, 0, 0, 1, 1])
    assert_array_equal(t.codebook.to_array(), [[0, 1], [2, 2]])
    assert_array_equal(t.to_array(), omega)


@settings(max_examples=120, deadline=None)
@given(vq_maps())
def test_dlvq_size_is_eq_4_11(m):
    t = layered_vqmap(m, 2)
    omega_bits = ref_omega_dlvq_bits(m.omega, m.n_codewords)
    codebook_bits = ref_codebook_dlvq_bits(m.codebook, m.n_actions)
    assert t.omega.size_bits == omega_bits
    assert t.codebook.size_bits == codebook_bits
    assert t.size_bits == omega_bits + codebook_bits
    assert t.size_bits <= m.size_bits
    assert t.blocking == m.blocking
    # a part kept plain is the VQ map's own table; a decomposed one is one layer deep
    assert t.omega.n_layers <= 1 and t.codebook.n_layers <= 1
    if isinstance(t.omega, PlainTable):
        assert_array_equal(t.omega.values, m.omega)
        assert omega_bits == m.table_bits
    else:
        assert omega_bits < m.table_bits
    if isinstance(t.codebook, PlainTable):
        assert_array_equal(t.codebook.values, m.codebook)
        assert codebook_bits == m.codebook_bits
    else:
        assert codebook_bits < m.codebook_bits
        assert t.codebook.blocking == codebook_blocking(m.n_codewords, m.blocking.n_elements)


@settings(max_examples=60, deadline=None)
@given(vq_maps(), st.integers(1, 4))
def test_n_layer_size_is_the_recursive_minimum(m, n):
    t = layered_vqmap(m, n)
    expect = (ref_best_bits(m.omega, m.n_codewords, "quantisation", n - 1)
              + ref_best_bits(m.codebook, m.n_actions, "codebook", n - 1))
    assert t.size_bits == expect


# ----------------------------------------------------------------------------- lossless
@settings(max_examples=80, deadline=None)
@given(vq_maps())
def test_layered_maps_are_lossless(m):
    policy = m.to_policy()
    N = m.n_states
    sizes = []
    for n in range(1, 5):
        t = layered_vqmap(m, n)
        assert 1 <= t.n_layers <= n
        assert t.shape == m.blocking.shape and t.n_symbols == m.n_actions
        assert_array_equal(t.lookup(np.arange(N)), policy)
        assert_array_equal(t.to_array().ravel(), policy)
        assert t.to_array().shape == m.blocking.shape
        for s in {0, N // 2, N - 1}:
            assert int(t.lookup(s)) == policy[s]
        assert t.size_bits <= m.size_bits
        assert t.size_bits == sum(leaf.size_bits for leaf in t.leaves())
        sizes.append(t.size_bits)
    # one layer is the VQ map itself; more layers never cost more
    assert sizes[0] == m.size_bits
    assert sizes == sorted(sizes, reverse=True)


def test_one_layer_is_the_vq_map():
    b = Blocking((4, 6), (2, 3))
    rng = np.random.default_rng(0)
    m = VQMap(rng.integers(0, 3, 4), rng.integers(0, 4, (3, 6)), b, 4)
    for t in (from_vqmap(m), layered_vqmap(m, 1)):
        assert isinstance(t.omega, PlainTable) and isinstance(t.codebook, PlainTable)
        assert_array_equal(t.omega.values, m.omega)
        assert_array_equal(t.codebook.values, m.codebook)
        assert t.size_bits == m.size_bits == 4 * 2 + 3 * 6 * 2
        assert t.n_layers == 1 and t.n_codewords == 3


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(0, 4), min_size=1, max_size=48), st.integers(1, 3))
def test_quantisation_table_compression_lossless(values, depth):
    values = np.array(values)
    K = int(values.max()) + 1
    t = compress_table(PlainTable(values, K), "quantisation", depth)
    assert_array_equal(t.to_array().ravel(), values)
    assert_array_equal(t.lookup(np.arange(values.size)), values)
    assert t.size_bits == ref_best_bits(values, K, "quantisation", depth)
    assert t.size_bits <= values.size * ceil_log2(K)


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 6), st.integers(1, 12), st.integers(1, 5), st.integers(0, 2**32 - 1))
def test_quantise_losslessly_any_blocking(rows, cols, M, seed):
    rng = np.random.default_rng(seed)
    values = rng.integers(0, M, size=(rows, cols))
    values[:, ::3] = values[:, :1]
    widths = (int(rng.choice(divisors(rows))), int(rng.choice(divisors(cols))))
    b = Blocking((rows, cols), widths)
    q = quantise_losslessly(values, M, b)
    assert_array_equal(q.to_array(), values)
    vectors = [values.ravel()[b.state_table()[v]] for v in range(b.n_vectors)]
    words, index = distinct_in_order(vectors)
    assert q.n_codewords == len(words)
    assert_array_equal(q.omega.to_array(), index)
    assert_array_equal(q.codebook.to_array(), np.array(words).reshape(len(words), -1))
    assert q.size_bits == b.n_vectors * ceil_log2(len(words)) + len(words) * b.n_elements * ceil_log2(M)


# ----------------------------------------------------------------------------- bits and bytes
def test_to_bits_hand_example():
    """Leaves in pre-order: omega (0 0 1) at 1 bit, then the codebook (1 2 3 0) at 2 bits."""
    t = QuantisedTable(Blocking((6,), (2,)), PlainTable([0, 0, 1], 2),
                       PlainTable([[1, 2], [3, 0]], 4))
    assert_array_equal(t.to_array(), [1, 2, 1, 2, 3, 0])
    assert_array_equal(to_bits(t), [0, 0, 1, 0, 1, 1, 0, 1, 1, 0, 0])
    assert tobytes(t) == bytes([0b00101101, 0b10000000])
    back = frombytes(tobytes(t), t.to_dict())
    assert_array_equal(back.to_array(), t.to_array())


@settings(max_examples=80, deadline=None)
@given(vq_maps(), st.integers(1, 4))
def test_bytes_round_trip(m, n):
    t = layered_vqmap(m, n)
    bits = to_bits(t)
    assert bits.size == t.size_bits
    assert set(np.unique(bits)) <= {0, 1}
    data = tobytes(t)
    assert isinstance(data, bytes) and len(data) == math.ceil(t.size_bits / 8)
    structure = json.loads(json.dumps(t.to_dict()))         # the structure is plain JSON
    back = frombytes(data, structure)
    assert back.size_bits == t.size_bits
    assert back.n_layers == t.n_layers
    assert back.to_dict() == t.to_dict()
    assert_array_equal(back.lookup(np.arange(m.n_states)), m.to_policy())
    assert tobytes(back) == data
    # one byte short or one too many is an error
    if data:
        with pytest.raises(ValueError):
            frombytes(data[:-1], structure)
    with pytest.raises(ValueError):
        frombytes(data + b"\x00", structure)


def test_frombytes_errors():
    t = QuantisedTable(Blocking((4,), (2,)), PlainTable([0, 1], 2), PlainTable([[0, 1], [2, 2]], 3))
    assert t.size_bits == 2 + 8
    data = tobytes(t)
    assert len(data) == 2
    with pytest.raises(ValueError, match="end inside"):
        frombytes(data[:1], t.to_dict())
    with pytest.raises(ValueError, match="takes 2 bytes, got 3"):
        frombytes(data + b"\x00", t.to_dict())
    # M = 3 has 2-bit fields: the field 11 is no symbol
    with pytest.raises(ValueError, match="is not a symbol"):
        frombytes(b"\xff\xff", t.to_dict())
    with pytest.raises(ValueError, match="unknown table kind"):
        frombytes(data, {"kind": "huffman"})


# ----------------------------------------------------------------------------- one symbol
def test_one_symbol_tables_take_no_bits():
    p = PlainTable(np.zeros((3, 5), dtype=int), 1)
    assert p.size_bits == 0
    assert to_bits(p).size == 0 and tobytes(p) == b""
    back = frombytes(b"", p.to_dict())
    assert_array_equal(back.to_array(), np.zeros((3, 5)))
    with pytest.raises(ValueError):
        frombytes(b"\x00", p.to_dict())
    # a VQ map over M = 1 with one codeword: 0 bits at every depth
    m = VQMap(np.zeros(4, dtype=int), np.zeros((1, 3), dtype=int), Blocking((12,), (3,)), 1)
    assert m.size_bits == 0
    for n in (1, 2, 3):
        t = layered_vqmap(m, n)
        assert t.size_bits == 0 and tobytes(t) == b""
        assert_array_equal(t.lookup(np.arange(12)), np.zeros(12))


def test_constant_table():
    """12 entries of symbol 3 out of 5 (3 bit each): plain 36 bit; cut into 12 vectors of
    length 1 there is one codeword, so omega takes 12 x 0 bit and the codebook 1 x 1 x 3 bit."""
    values = np.full(12, 3)
    plain = PlainTable(values, 5)
    assert plain.size_bits == 36
    for depth in (1, 2, 3):
        t = compress_table(plain, "quantisation", depth)
        assert t.size_bits == 3 == ref_best_bits(values, 5, "quantisation", depth)
        assert_array_equal(t.to_array(), values)
    t = compress_table(plain, "quantisation", 1)
    assert t.blocking == Blocking((12,), (1,))
    assert t.omega.size_bits == 0 and t.codebook.size_bits == 3
    # a constant codebook (4 codewords x 6 elements of action 2, M = 4): 48 bit plain;
    # one distinct column: 6 x 0 + 1 x 4 x 2 = 8 bit; two layers: that column of 4 equal
    # entries as 4 vectors of length 1 -> 4 x 0 + 1 x 2 = 2 bit
    cb = PlainTable(np.full((4, 6), 2), 4)
    assert cb.size_bits == 48
    assert compress_table(cb, "codebook", 1).size_bits == 8
    assert compress_table(cb, "codebook", 2).size_bits == 2
    assert_array_equal(compress_table(cb, "codebook", 2).to_array(), np.full((4, 6), 2))


def test_ties_keep_the_plain_table():
    """omega = (0 1 2 3), N_c = 4: every cut costs at least the plain 8 bit."""
    t = compress_table(PlainTable([0, 1, 2, 3], 4), "quantisation", 3)
    assert isinstance(t, PlainTable) and t.size_bits == 8
    assert compress_table(PlainTable([0, 1, 2, 3], 4), "quantisation", 0) is not None


# ----------------------------------------------------------------------------- validation
def test_invalid_constructions():
    b = Blocking((6,), (2,))                                 # N_nu = 3, N_eps = 2
    cb = PlainTable([[0, 1], [1, 0]], 2)
    with pytest.raises(ValueError, match="N_nu = 3"):
        QuantisedTable(b, PlainTable([0, 1], 2), cb)
    with pytest.raises(ValueError, match="N_eps = 2"):
        QuantisedTable(b, PlainTable([0, 1, 0], 2), PlainTable([[0, 1, 1], [1, 0, 0]], 2))
    with pytest.raises(ValueError, match="N_eps = 2"):
        QuantisedTable(b, PlainTable([0, 1, 0], 2), PlainTable([0, 1, 1, 0], 2))
    with pytest.raises(ValueError, match="indexes 3 codewords but the codebook has 2"):
        QuantisedTable(b, PlainTable([0, 1, 0], 3), cb)
    with pytest.raises(ValueError, match=r"entry 2 = 3 is not a symbol 0\.\.2"):
        PlainTable([0, 1, 3], 3)
    with pytest.raises(ValueError, match=r"entry 1 = -1 is not a symbol 0\.\.2"):
        PlainTable([0, -1, 1], 3)
    with pytest.raises(ValueError, match="role"):
        compress_table(PlainTable([0, 1], 2), "omega", 1)
    with pytest.raises(ValueError, match="role"):
        compress_table(PlainTable([0, 1], 2), "omega", 0)
    with pytest.raises(ValueError, match="2-D"):
        compress_table(PlainTable([0, 1, 1], 2), "codebook", 1)
    with pytest.raises(ValueError, match="does not fit"):
        quantise_losslessly(np.zeros(5, dtype=int), 2, b)
    m = VQMap([0, 1, 0], [[0, 1], [1, 1]], b, 2)
    with pytest.raises(ValueError, match="at least 1"):
        layered_vqmap(m, 0)
