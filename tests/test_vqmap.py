"""vqmdp.vq.vqmap: VQ state-action maps, their lookup (Fig. 3.6), size (Eq. 3.18) and bytes."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from vq_reference import ref_nu_eps
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.pnn import Clustering
from vqmdp.vq.vqmap import VQMap


def divisors(s):
    return [d for d in range(1, s + 1) if s % d == 0]


def ceil_log2(k):
    return math.ceil(math.log2(k)) if k > 1 else 0


@st.composite
def vq_maps(draw, max_dim=3):
    ndim = draw(st.integers(1, max_dim))
    shape = tuple(draw(st.lists(st.integers(1, 12 if ndim <= 2 else 5), min_size=ndim, max_size=ndim)))
    widths = tuple(draw(st.sampled_from(divisors(s))) for s in shape)
    b = Blocking(shape, widths)
    Nc = draw(st.integers(1, b.n_vectors))
    M = draw(st.integers(1, 9))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    omega = rng.integers(0, Nc, size=b.n_vectors)
    codebook = rng.integers(0, M, size=(Nc, b.n_elements))
    return VQMap(omega, codebook, b, M)


# ----------------------------------------------------------------------------- lookup
@settings(max_examples=150, deadline=None)
@given(vq_maps())
def test_lookup_is_fig_3_6(m):
    b = m.blocking
    i = np.arange(b.n_states)
    nu, eps = ref_nu_eps(b.shape, b.widths, i)
    expected = m.codebook[m.omega[nu], eps]              # j = c(omega(nu(i)), eps(i))
    policy = m.to_policy()
    assert policy.shape == (b.n_states,)
    assert_array_equal(policy, expected)
    assert_array_equal(m.lookup(i), expected)
    for s in {0, b.n_states - 1, b.n_states // 2}:
        assert m.lookup(s) == policy[s]


def test_lookup_hand_example():
    # Fig. 3.7 blocking; vector v uses codeword v % 2; codeword 0 = all a0, codeword 1 = 0..9 % 4
    b = Blocking((10, 10), (2, 5))
    m = VQMap(np.arange(10) % 2, [[0] * 10, [e % 4 for e in range(10)]], b, 4)
    assert m.lookup(0) == 0                             # vector 0 -> codeword 0
    assert m.lookup(5) == 0                             # vector 1, element 0 of codeword 1
    assert m.lookup(16) == 2                            # vector 1 (i_x = 6, i_y = 1), element 6
    assert m.lookup(99) == 1                            # vector 9, element 9 -> 9 % 4
    assert m.lookup(23) == 0                            # vector 2 -> codeword 0


# ----------------------------------------------------------------------------- Eq. 3.18
@pytest.mark.parametrize("shape, widths, Nc, M, total, codebook_bits", [
    ((100, 100), (1, 100), 10, 4, 2400, 2000),          # Eq. 3.35, (w_x, w_y) = (100, 1)
    ((100, 100), (10, 10), 10, 4, 2400, 2000),          # Fig. 3.10's other blocking
    ((400, 400), (1, 400), 16, 4, 14_400, 12_800),      # Table 3.2
    ((400, 400), (1, 400), 256, 4, 208_000, 204_800),
    ((10, 10), (1, 10), 6, 4, 150, 120),
    ((10, 10), (1, 10), 8, 4, 190, 160),
    ((40, 40), (1, 40), 5, 4, 520, 400),                # Table 3.1 (a-2)
    ((200, 200), (1, 200), 32, 4, 13_800, 12_800),      # Table 3.1 (b-2)
    ((400, 400), (1, 400), 64, 4, 53_600, 51_200),      # Table 3.1 (c-2)
])
def test_size_thesis_numbers(shape, widths, Nc, M, total, codebook_bits):
    b = Blocking(shape, widths)
    m = VQMap(np.zeros(b.n_vectors, dtype=int), np.zeros((Nc, b.n_elements), dtype=int), b, M)
    assert m.size_bits == total
    assert m.codebook_bits == codebook_bits
    assert m.table_bits == total - codebook_bits
    assert len(m.tobytes()) == math.ceil(total / 8)


@settings(max_examples=100, deadline=None)
@given(vq_maps())
def test_size_is_eq_3_18(m):
    b = m.blocking
    L = b.n_vectors * ceil_log2(m.n_codewords) + b.n_elements * m.n_codewords * ceil_log2(m.n_actions)
    assert m.size_bits == L
    assert m.n_codewords == m.codebook.shape[0]


@pytest.mark.parametrize("M", [1, 2, 4, 5])
def test_one_codeword_has_no_table_bits(M):
    b = Blocking.horizontal((10, 10))
    cw = np.arange(10) % M
    m = VQMap(np.zeros(10, dtype=int), [cw], b, M)
    assert m.table_bits == 0
    assert m.size_bits == m.codebook_bits == 10 * ceil_log2(M)
    assert_array_equal(m.to_policy(), np.tile(cw, 10))
    data = m.tobytes()
    assert len(data) == math.ceil(m.size_bits / 8)
    back = VQMap.frombytes(data, b, 1, M)
    assert_array_equal(back.to_policy(), m.to_policy())


# ----------------------------------------------------------------------------- bytes
def test_bytes_hand_example():
    """omega's 1-bit fields "1 0", then the codebook's 2-bit fields 00 01 10 11:
    1000011011 padded to 10000110 11000000."""
    m = VQMap([1, 0], [[0, 1], [2, 3]], Blocking.horizontal((2, 2)), 4)
    assert m.size_bits == 10
    assert m.tobytes() == bytes([0b10000110, 0b11000000])
    back = VQMap.frombytes(bytes([0b10000110, 0b11000000]), Blocking.horizontal((2, 2)), 2, 4)
    assert_array_equal(back.omega, [1, 0])
    assert_array_equal(back.codebook, [[0, 1], [2, 3]])


@settings(max_examples=150, deadline=None)
@given(vq_maps())
def test_bytes_round_trip(m):
    data = m.tobytes()
    assert isinstance(data, bytes)
    assert len(data) == math.ceil(m.size_bits / 8)
    back = VQMap.frombytes(data, m.blocking, m.n_codewords, m.n_actions)
    assert_array_equal(back.omega, m.omega)
    assert_array_equal(back.codebook, m.codebook)
    assert back.blocking == m.blocking and back.n_actions == m.n_actions
    assert back.tobytes() == data
    assert_array_equal(back.to_policy(), m.to_policy())


def test_frombytes_errors():
    b = Blocking.horizontal((2, 2))
    with pytest.raises(ValueError, match="takes 2 bytes, got 3"):
        VQMap.frombytes(bytes(3), b, 2, 4)
    with pytest.raises(ValueError, match="takes 2 bytes, got 1"):
        VQMap.frombytes(bytes(1), b, 2, 4)
    # N_c = 3 uses 2-bit fields; the field 11 is no codeword
    with pytest.raises(ValueError, match=r"omega\[1\] = 3 is not a codeword 0\.\.2"):
        VQMap.frombytes(bytes([0b00110000, 0]), b, 3, 4)
    # M = 3 uses 2-bit fields; the field 11 is no action
    with pytest.raises(ValueError, match=r"codebook\[0, 1\] = 3 is not an action 0\.\.2"):
        VQMap.frombytes(bytes([0b00110000]), b, 1, 3)


# ----------------------------------------------------------------------------- validation
def test_invalid_entries_named():
    b = Blocking.horizontal((3, 4))                      # N_nu = 3, N_eps = 4
    good_cb = np.zeros((2, 4), dtype=int)
    with pytest.raises(ValueError, match=r"omega\[1\] = 2 is not a codeword 0\.\.1"):
        VQMap([0, 2, 1], good_cb, b, 4)
    with pytest.raises(ValueError, match=r"omega\[2\] = -1 is not a codeword 0\.\.1"):
        VQMap([0, 1, -1], good_cb, b, 4)
    cb = good_cb.copy()
    cb[1, 3] = 4
    with pytest.raises(ValueError, match=r"codebook\[1, 3\] = 4 is not an action 0\.\.3"):
        VQMap([0, 1, 1], cb, b, 4)
    cb[1, 3], cb[0, 2] = 0, -1
    with pytest.raises(ValueError, match=r"codebook\[0, 2\] = -1 is not an action 0\.\.3"):
        VQMap([0, 1, 1], cb, b, 4)
    with pytest.raises(ValueError, match="N_nu = 3"):
        VQMap([0, 1], good_cb, b, 4)
    with pytest.raises(ValueError, match="N_eps = 4"):
        VQMap([0, 1, 1], np.zeros((2, 3), dtype=int), b, 4)


def test_from_clustering():
    b = Blocking((4, 4), (2, 2))
    cl = Clustering(np.array([1, 0, 0, 1]), np.array([[0, 1, 2, 3], [3, 3, 3, 3]]), 0.0)
    m = VQMap.from_clustering(cl, b, 4)
    assert_array_equal(m.omega, cl.assignment)
    assert_array_equal(m.codebook, cl.codebook)
    # vectors 0 and 3 (top-left and bottom-right 2 x 2 blocks) are all a3
    assert_array_equal(m.to_policy().reshape(4, 4), [[3, 3, 0, 1],
                                                     [3, 3, 2, 3],
                                                     [0, 1, 3, 3],
                                                     [2, 3, 3, 3]])
