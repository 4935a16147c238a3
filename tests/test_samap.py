"""vqmdp.samap: the state-action map format of Fig. 2.1 and its size, Eq. 2.2."""
from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vqmdp.samap import StateActionMap, bits_per_action, pack_indices, unpack_indices


def test_fig_2_1_example():
    m = StateActionMap([3, 2, 7, 2, 6], 8)
    assert m.bits_per_state == 3
    assert m.to_bitstring() == "011010111010110"
    assert m.size_bits == 15
    # bytes: the bit string packed MSB first, zero-padded: 01101011 10101100
    assert m.tobytes() == bytes([0b01101011, 0b10101100])
    assert m.to_bitstring(row_length=2) == "011010\n111010\n110"


def test_fig_2_12_codes():
    # a_left 00, a_right 01, a_down 10, a_up 11
    assert StateActionMap([0, 1, 2, 3], 4).to_bitstring() == "00011011"


@pytest.mark.parametrize("M", list(range(1, 257)))
def test_bits_per_action_is_ceil_log2(M):
    # Eq. 2.2; a single choice needs no bits (Eq. 3.18 with N_c = 1)
    assert bits_per_action(M) == math.ceil(math.log2(M))


@pytest.mark.parametrize("M", [2, 3, 4, 5, 7, 8, 9, 16, 17, 31, 64, 100, 128, 129, 200, 255, 256])
def test_pack_unpack_round_trip(M):
    rng = np.random.default_rng(M)
    for N in (1, 7, 8, 13, 100, 1001):
        actions = rng.integers(0, M, size=N)
        m = StateActionMap(actions, M)
        data = m.tobytes()
        b = math.ceil(math.log2(M))
        assert m.size_bits == b * N                       # Eq. 2.2
        assert len(data) == math.ceil(b * N / 8)
        back = StateActionMap.frombytes(data, N, M)
        assert_array_equal(back.actions, actions)
        assert back.n_actions == M
        # the bytes are exactly the bit string of Fig. 2.1, packed big-endian
        bits = "".join(format(int(a), f"0{b}b") for a in actions)
        assert m.to_bitstring() == bits
        padded = bits + "0" * (-len(bits) % 8)
        assert data == int(padded, 2).to_bytes(len(padded) // 8, "big")


def test_pack_indices_low_level():
    assert pack_indices(np.array([1, 0, 1]), 1) == bytes([0b10100000])
    assert_array_equal(unpack_indices(bytes([0b10100000]), 3, 1), [1, 0, 1])
    with pytest.raises(ValueError, match="need 1 bytes"):
        unpack_indices(b"\x00\x00", 3, 1)


def test_invalid_maps_refused():
    with pytest.raises(ValueError, match=r"actions\[1\] = 4"):
        StateActionMap([0, 4, 1], 4)
    with pytest.raises(ValueError, match=r"actions\[0\] = -1"):
        StateActionMap([-1], 4)
    with pytest.raises(ValueError):
        StateActionMap([[0, 1]], 4)
    with pytest.raises(ValueError):
        bits_per_action(0)
    # 3 bits can hold 5..7, which are not actions of M = 5
    with pytest.raises(ValueError, match="not in 0..4"):
        StateActionMap.frombytes(bytes([0b11100000]), 1, 5)
    with pytest.raises(ValueError):
        StateActionMap.frombytes(b"\x00", 5, 4)    # 5 states at 2 bits need 2 bytes


def test_lookup():
    m = StateActionMap([2, 0, 3], 4)
    assert m[2] == 3 and m.n_states == 3
