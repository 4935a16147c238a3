"""VQ state-action maps (Sec. 3.3): a quantisation table omega and a codebook c.

The action of state i is c[omega[nu(i)], epsilon(i)] (Fig. 3.6, lines 6-9). On a robot the
map is two bit strings: omega at ceil(log2 N_c) bits per vector, then the codebook at
ceil(log2 M) bits per element, L = N_nu ceil(log2 N_c) + N_eps N_c ceil(log2 M) (Eq. 3.18).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..samap import bits_per_action, bits_to_indices, index_bits
from .blocking import Blocking


def vq_size_bits(blocking: Blocking, n_codewords: int, n_actions: int) -> int:
    """Eq. 3.18: L = N_nu ceil(log2 N_c) + N_eps N_c ceil(log2 M)."""
    return (blocking.n_vectors * bits_per_action(n_codewords)
            + blocking.n_elements * n_codewords * bits_per_action(n_actions))


def max_codewords(blocking: Blocking, n_actions: int, limit_bits: int) -> int:
    """The largest N_c whose map fits in ``limit_bits`` (0 if none does)."""
    low, high = 0, blocking.n_vectors
    while low < high:   # the size grows with N_c
        mid = (low + high + 1) // 2
        if vq_size_bits(blocking, mid, n_actions) <= limit_bits:
            low = mid
        else:
            high = mid - 1
    return low


@dataclass
class VQMap:
    omega: np.ndarray       # (N_nu,) codeword index of each vector
    codebook: np.ndarray    # (N_c, N_eps) action index of each element of each codeword
    blocking: Blocking
    n_actions: int

    def __post_init__(self):
        self.omega = np.ascontiguousarray(self.omega, dtype=np.int64)
        self.codebook = np.ascontiguousarray(self.codebook, dtype=np.int64)
        self.n_actions = int(self.n_actions)
        b = self.blocking
        if self.omega.shape != (b.n_vectors,):
            raise ValueError(f"omega must have N_nu = {b.n_vectors} entries, got {self.omega.shape}")
        if self.codebook.ndim != 2 or self.codebook.shape[1] != b.n_elements:
            raise ValueError(f"codebook must be (N_c, N_eps = {b.n_elements}), got {self.codebook.shape}")
        if self.omega.size and (self.omega.min() < 0 or self.omega.max() >= self.n_codewords):
            i = int(np.flatnonzero((self.omega < 0) | (self.omega >= self.n_codewords))[0])
            raise ValueError(f"omega[{i}] = {self.omega[i]} is not a codeword 0..{self.n_codewords - 1}")
        bad = np.argwhere((self.codebook < 0) | (self.codebook >= self.n_actions))
        if bad.size:
            c, e = map(int, bad[0])
            raise ValueError(f"codebook[{c}, {e}] = {self.codebook[c, e]} is not an action "
                             f"0..{self.n_actions - 1}")

    @property
    def n_codewords(self) -> int:
        return int(self.codebook.shape[0])

    @property
    def n_states(self) -> int:
        return self.blocking.n_states

    @property
    def table_bits(self) -> int:
        return self.blocking.n_vectors * bits_per_action(self.n_codewords)

    @property
    def codebook_bits(self) -> int:
        return self.blocking.n_elements * self.n_codewords * bits_per_action(self.n_actions)

    @property
    def size_bits(self) -> int:
        """Eq. 3.18."""
        return vq_size_bits(self.blocking, self.n_codewords, self.n_actions)

    def lookup(self, i):
        """Fig. 3.6 lines 6-9 for state index (or indices) i."""
        if self.blocking.contiguous:    # nu(i), epsilon(i) = divmod(i, N_eps) (Eq. 6.21)
            i = np.asarray(i, dtype=np.int64)
            if np.any(i < 0) or np.any(i >= self.n_states):
                raise ValueError(f"state index outside 0..{self.n_states - 1}")
            i_nu, i_eps = np.divmod(i, self.blocking.n_elements)
        else:
            i_nu, i_eps = self.blocking.nu(i), self.blocking.epsilon(i)
        return self.codebook[self.omega[i_nu], i_eps]

    def to_policy(self) -> np.ndarray:
        """The action of every state (the map pi' that the VQ map stands for)."""
        return self.blocking.unblock(self.codebook[self.omega])

    def tobytes(self) -> bytes:
        """omega's fields then the codebook's, one bit stream, zero-padded to whole bytes."""
        bits = np.concatenate([index_bits(self.omega, bits_per_action(self.n_codewords)),
                               index_bits(self.codebook.ravel(), bits_per_action(self.n_actions))])
        return np.packbits(bits).tobytes()

    @classmethod
    def frombytes(cls, data: bytes, blocking: Blocking, n_codewords: int, n_actions: int) -> "VQMap":
        tb = blocking.n_vectors * bits_per_action(n_codewords)
        cb = blocking.n_elements * n_codewords * bits_per_action(n_actions)
        if len(data) != (tb + cb + 7) // 8:
            raise ValueError(f"a VQ map of {tb + cb} bits takes {(tb + cb + 7) // 8} bytes, got {len(data)}")
        flat = np.unpackbits(np.frombuffer(data, dtype=np.uint8))
        omega = bits_to_indices(flat[:tb], blocking.n_vectors, bits_per_action(n_codewords))
        codebook = bits_to_indices(flat[tb:tb + cb], blocking.n_elements * n_codewords,
                                   bits_per_action(n_actions)).reshape(n_codewords, -1)
        return cls(omega, codebook, blocking, n_actions)

    @classmethod
    def from_clustering(cls, clustering, blocking: Blocking, n_actions: int) -> "VQMap":
        return cls(clustering.assignment, clustering.codebook, blocking, n_actions)
