"""Rectangular blocking of a grid's state-action map into vectors (Eq. 3.10-3.16, 3.30, 6.14).

A block has width w_k cells along axis k (each width must divide its axis). With block
multi-index b_k = i_k // w_k and element multi-index e_k = i_k % w_k, the vector index nu(i)
and the element index epsilon(i) are b and e raveled with the last axis fastest. On the
puddle world's axes (y, x) this is Eq. 3.30:
    nu = floor(i_x / w_x) + (sqrt(N) / w_x) floor(i_y / w_y),
    epsilon = i_x % w_x + w_x (i_y % w_y).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def strides(shape):
    s = np.ones(len(shape), dtype=np.int64)
    for k in range(len(shape) - 2, -1, -1):
        s[k] = s[k + 1] * shape[k + 1]
    return s


@dataclass(frozen=True)
class Blocking:
    """Blocks of ``widths`` cells on a grid of ``shape`` (axes slowest first)."""

    shape: tuple[int, ...]
    widths: tuple[int, ...]

    def __post_init__(self):
        shape = tuple(int(s) for s in self.shape)
        widths = tuple(int(w) for w in self.widths)
        if len(shape) != len(widths):
            raise ValueError(f"blocking needs one width per axis: shape {shape}, widths {widths}")
        for k, (s, w) in enumerate(zip(shape, widths)):
            if w < 1 or s % w:
                divisors = [d for d in range(1, s + 1) if s % d == 0]
                raise ValueError(f"block width {w} on axis {k} does not divide its {s} cells; "
                                 f"allowed widths: {divisors}")
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "widths", widths)

    @classmethod
    def horizontal(cls, shape):
        """One vector per grid row of the fastest axis: (w_x, w_y) = (sqrt N, 1) in 2-D (Eq. 3.31)."""
        return cls(shape, (1,) * (len(shape) - 1) + (shape[-1],))

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    @property
    def blocks_shape(self) -> tuple[int, ...]:
        return tuple(s // w for s, w in zip(self.shape, self.widths))

    @property
    def n_vectors(self) -> int:
        """N_nu."""
        return int(np.prod(self.blocks_shape))

    @property
    def n_elements(self) -> int:
        """N_epsilon."""
        return int(np.prod(self.widths))

    def _multi(self, i):
        i = np.asarray(i, dtype=np.int64)
        if np.any(i < 0) or np.any(i >= self.n_states):
            raise ValueError(f"state index outside 0..{self.n_states - 1}")
        return [(i // st) % s for st, s in zip(strides(self.shape), self.shape)]

    def nu(self, i) -> np.ndarray:
        """Vector index of state i (Eq. 3.10)."""
        multi = self._multi(i)
        return sum((m // w) * st for m, w, st in zip(multi, self.widths, strides(self.blocks_shape)))

    def epsilon(self, i) -> np.ndarray:
        """Element index of state i (Eq. 3.11)."""
        multi = self._multi(i)
        return sum((m % w) * st for m, w, st in zip(multi, self.widths, strides(self.widths)))

    def mu(self, iv, ie) -> np.ndarray:
        """State index of element ie of vector iv (Eq. 3.16), the inverse of (nu, epsilon)."""
        iv, ie = np.asarray(iv, dtype=np.int64), np.asarray(ie, dtype=np.int64)
        if np.any(iv < 0) or np.any(iv >= self.n_vectors):
            raise ValueError(f"vector index outside 0..{self.n_vectors - 1}")
        if np.any(ie < 0) or np.any(ie >= self.n_elements):
            raise ValueError(f"element index outside 0..{self.n_elements - 1}")
        out = np.zeros(np.broadcast(iv, ie).shape, dtype=np.int64)
        for k, (st, bs, ws, w) in enumerate(zip(strides(self.shape), strides(self.blocks_shape),
                                                strides(self.widths), self.widths)):
            b = (iv // bs) % self.blocks_shape[k]
            e = (ie // ws) % w
            out = out + (b * w + e) * st
        return out

    def state_table(self) -> np.ndarray:
        """mu for every (vector, element): shape (N_nu, N_epsilon)."""
        return self.mu(np.arange(self.n_vectors)[:, None], np.arange(self.n_elements)[None, :])

    @property
    def contiguous(self) -> bool:
        """Whole trailing axes and single cells on the leading ones (Eq. 6.21): vector nu is
        states nu N_eps .. (nu + 1) N_eps - 1, and blocking is a reshape."""
        k = len(self.shape)
        while k and self.widths[k - 1] == self.shape[k - 1]:
            k -= 1
        return all(w == 1 for w in self.widths[:k])

    def vectors(self, per_state) -> np.ndarray:
        """Arrange a per-state array (N, ...) as vectors (N_nu, N_epsilon, ...) (Eq. 3.15)."""
        per_state = np.asarray(per_state)
        if per_state.shape[0] != self.n_states:
            raise ValueError(f"need {self.n_states} states, got {per_state.shape[0]}")
        if self.contiguous:
            return per_state.reshape((self.n_vectors, self.n_elements) + per_state.shape[1:])
        return per_state[self.state_table()]

    def unblock(self, vectors) -> np.ndarray:
        """Inverse of ``vectors``: (N_nu, N_epsilon, ...) back to per-state order."""
        vectors = np.asarray(vectors)
        if vectors.shape[:2] != (self.n_vectors, self.n_elements):
            raise ValueError(f"need shape ({self.n_vectors}, {self.n_elements}, ...), got {vectors.shape}")
        if self.contiguous:
            return vectors.reshape((self.n_states,) + vectors.shape[2:])
        out = np.empty((self.n_states,) + vectors.shape[2:], dtype=vectors.dtype)
        out[self.state_table()] = vectors
        return out

    def to_dict(self) -> dict:
        return {"shape": list(self.shape), "widths": list(self.widths)}
