"""State-action maps: one action index per state at ceil(log2 M) bits, no delimiters (Fig. 2.1).

Bit order: state 0's index comes first, each index most significant bit first, so the bit
string reads as Fig. 2.12 prints it (a_left 00, a_right 01, a_down 10, a_up 11 for the
puddle world). Bytes are that bit string packed big-endian, zero-padded at the end.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


def bits_per_action(n_actions: int) -> int:
    """ceil(log2 M) (Eq. 2.2); 0 when there is only one choice (Eq. 3.18 with N_c = 1)."""
    if n_actions < 1:
        raise ValueError(f"n_actions must be positive, got {n_actions}")
    return int(n_actions - 1).bit_length()


def pack_indices(values: np.ndarray, bits: int) -> bytes:
    """Concatenate ``bits``-bit unsigned fields MSB first and pack them into bytes."""
    values = np.asarray(values, dtype=np.uint64)
    return np.packbits(index_bits(values, bits)).tobytes()


def index_bits(values: np.ndarray, bits: int) -> np.ndarray:
    """The bit sequence (uint8 0/1) of ``bits``-bit fields, MSB first."""
    values = np.asarray(values, dtype=np.uint64).ravel()
    if bits and values.size and int(values.max()) >> bits:
        raise ValueError(f"value {int(values.max())} does not fit in {bits} bits")
    shifts = np.arange(bits - 1, -1, -1, dtype=np.uint64)
    return ((values[:, None] >> shifts[None, :]) & np.uint64(1)).astype(np.uint8).ravel()


def bits_to_indices(flat: np.ndarray, count: int, bits: int) -> np.ndarray:
    """Inverse of ``index_bits``."""
    if bits == 0:
        return np.zeros(count, dtype=np.int64)
    weights = (np.uint64(1) << np.arange(bits - 1, -1, -1, dtype=np.uint64))
    return (flat[: count * bits].reshape(count, bits).astype(np.uint64) * weights).sum(axis=1).astype(np.int64)


def unpack_indices(data: bytes, count: int, bits: int) -> np.ndarray:
    """Inverse of ``pack_indices``."""
    need = (count * bits + 7) // 8
    if len(data) != need:
        raise ValueError(f"{count} fields of {bits} bits need {need} bytes, got {len(data)}")
    return bits_to_indices(np.unpackbits(np.frombuffer(data, dtype=np.uint8)), count, bits)


@dataclass
class StateActionMap:
    """pi_MAP : I_S -> I_A (Eq. 2.1) of N states and M actions."""

    actions: np.ndarray
    n_actions: int

    def __post_init__(self):
        self.actions = np.ascontiguousarray(self.actions, dtype=np.int64)
        if self.actions.ndim != 1:
            raise ValueError("actions must be a 1-D array of action indices")
        self.n_actions = int(self.n_actions)
        bad = np.flatnonzero((self.actions < 0) | (self.actions >= self.n_actions))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"actions[{i}] = {self.actions[i]} is not in 0..{self.n_actions - 1}")

    @property
    def n_states(self) -> int:
        return int(self.actions.size)

    @property
    def bits_per_state(self) -> int:
        return bits_per_action(self.n_actions)

    @property
    def size_bits(self) -> int:
        """L = ceil(log2 M) N (Eq. 2.2)."""
        return self.bits_per_state * self.n_states

    def __getitem__(self, i):
        return self.actions[i]

    def lookup(self, i):
        """The action of state index (or indices) i, as every compressed map reads it."""
        return self.actions[i]

    def to_policy(self) -> np.ndarray:
        return self.actions

    def tobytes(self) -> bytes:
        return pack_indices(self.actions, self.bits_per_state)

    @classmethod
    def frombytes(cls, data: bytes, n_states: int, n_actions: int) -> "StateActionMap":
        return cls(unpack_indices(data, n_states, bits_per_action(n_actions)), n_actions)

    def to_bitstring(self, row_length: int | None = None) -> str:
        """The raw bit sequence; with ``row_length`` states per line, as Fig. 2.12 lays it out."""
        b = self.bits_per_state
        bits = "".join(map(str, index_bits(self.actions, b)))
        if not row_length:
            return bits
        step = row_length * b
        return "\n".join(bits[k:k + step] for k in range(0, len(bits), step))


@numba.njit(cache=True, inline="always")
def read_field(buf, pos, w):
    """The w-bit field starting at bit ``pos`` of a packed string (uint8, MSB first): what a
    robot reads of a tree map's record."""
    v = 0
    for t in range(w):
        p = pos + t
        v = (v << 1) | ((buf[p >> 3] >> (7 - (p & 7))) & 1)
    return v
