"""Partitioned VQ maps (Sec. 4.3.4): the state set split into sub-maps, each compressed alone.

A ``Partition`` cuts a grid along one axis into consecutive slabs S_j. kappa(i) is the slab of
state i and iota(i) its local index, the state's cells raveled in the slab's own shape (axes
slowest first, as on the whole grid). A slab's sub-map can be any map that reads an action by
``lookup(local index)`` and counts ``size_bits``: a plain ``StateActionMap``, a ``VQMap`` over
the slab's shape, a multi-layered table, or a ``PartitionedMap`` of the slab along another axis.
The size is the sum of the sub-maps' sizes, Eq. 4.14 when they are VQ maps; kappa and iota are
code, not data.

PNN on N_p slabs of N/N_p states costs O(M N^3 / (N_eps N_p)^2) instead of O(M N^3 / N_eps^2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..samap import StateActionMap
from .blocking import Blocking, strides
from .lloyd import lloyd
from .pnn import pnn
from .vqmap import VQMap


@dataclass(frozen=True)
class Partition:
    """Slabs of a grid of ``shape`` split along ``axis`` before each position in ``cuts``."""

    shape: tuple[int, ...]
    axis: int
    cuts: tuple[int, ...]

    def __post_init__(self):
        shape = tuple(int(s) for s in self.shape)
        cuts = tuple(int(c) for c in self.cuts)
        axis = int(self.axis)
        if not 0 <= axis < len(shape):
            raise ValueError(f"axis {axis} is not an axis of a {len(shape)}-D grid")
        if any(b <= a for a, b in zip((0,) + cuts, cuts + (shape[axis],))):
            raise ValueError(f"cuts {cuts} must increase strictly inside 1..{shape[axis] - 1}")
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "cuts", cuts)

    @classmethod
    def even(cls, shape, axis: int, n_parts: int) -> "Partition":
        """n_parts slabs of equal thickness (the axis must divide)."""
        if not 0 <= int(axis) < len(shape):
            raise ValueError(f"axis {axis} is not an axis of a {len(shape)}-D grid")
        length = int(shape[axis])
        if n_parts < 1 or length % n_parts:
            raise ValueError(f"{n_parts} slabs do not divide the {length} cells of axis {axis}")
        step = length // n_parts
        return cls(shape, axis, tuple(range(step, length, step)))

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_parts(self) -> int:
        """N_p."""
        return len(self.cuts) + 1

    @property
    def bounds(self) -> np.ndarray:
        return np.array((0,) + self.cuts + (self.shape[self.axis],), dtype=np.int64)

    def part_shape(self, j: int) -> tuple[int, ...]:
        if not 0 <= j < self.n_parts:
            raise ValueError(f"slab {j} is not in 0..{self.n_parts - 1}")
        lo, hi = self.bounds[j], self.bounds[j + 1]
        return self.shape[:self.axis] + (int(hi - lo),) + self.shape[self.axis + 1:]

    def _coords(self, i):
        i = np.asarray(i, dtype=np.int64)
        if np.any(i < 0) or np.any(i >= self.n_states):
            raise ValueError(f"state index outside 0..{self.n_states - 1}")
        return [(i // st) % s for st, s in zip(strides(self.shape), self.shape)]

    def kappa(self, i) -> np.ndarray:
        """Slab index of state i."""
        coord = self._coords(i)[self.axis]
        return np.searchsorted(self.bounds, coord, side="right") - 1

    def iota(self, i) -> np.ndarray:
        """Local index of state i inside its slab."""
        coords = self._coords(i)
        j = np.searchsorted(self.bounds, coords[self.axis], side="right") - 1
        coords[self.axis] = coords[self.axis] - self.bounds[j]
        thickness = self.bounds[j + 1] - self.bounds[j]
        local = np.zeros_like(coords[0])
        for k, c in enumerate(coords):
            local = local * (thickness if k == self.axis else self.shape[k]) + c
        return local

    def states(self, j: int) -> np.ndarray:
        """Global indices of slab j's states, in local-index order."""
        if not 0 <= j < self.n_parts:
            raise ValueError(f"slab {j} is not in 0..{self.n_parts - 1}")
        ranges = [np.arange(s) for s in self.shape]
        ranges[self.axis] = np.arange(self.bounds[j], self.bounds[j + 1])
        mesh = np.meshgrid(*ranges, indexing="ij")
        return sum(m * st for m, st in zip(mesh, strides(self.shape))).ravel()

    def to_dict(self) -> dict:
        return {"shape": list(self.shape), "axis": self.axis, "cuts": list(self.cuts)}


@dataclass
class PartitionedMap:
    """pi(i) = pi_kappa(i)(iota(i)), one sub-map per slab."""

    partition: Partition
    submaps: list

    def __post_init__(self):
        if len(self.submaps) != self.partition.n_parts:
            raise ValueError(f"{self.partition.n_parts} slabs need as many sub-maps, "
                             f"got {len(self.submaps)}")
        for j, sub in enumerate(self.submaps):
            need = int(np.prod(self.partition.part_shape(j)))
            got = _n_states(sub)
            if got != need:
                raise ValueError(f"sub-map {j} has {got} states, slab {j} has {need}")

    @property
    def n_states(self) -> int:
        return self.partition.n_states

    @property
    def size_bits(self) -> int:
        """Eq. 4.14 (for VQ sub-maps): the sum of the sub-maps' sizes."""
        return int(sum(sub.size_bits for sub in self.submaps))

    def lookup(self, i):
        i = np.asarray(i, dtype=np.int64)
        j = np.atleast_1d(self.partition.kappa(i))
        local = np.atleast_1d(self.partition.iota(i))
        out = np.empty(j.shape, dtype=np.int64)
        for p, sub in enumerate(self.submaps):
            mask = j == p
            if mask.any():
                out[mask] = sub.lookup(local[mask])
        return out.reshape(i.shape) if i.ndim else out[0]

    def to_policy(self) -> np.ndarray:
        out = np.empty(self.n_states, dtype=np.int64)
        for j, sub in enumerate(self.submaps):
            out[self.partition.states(j)] = np.asarray(sub.lookup(np.arange(_n_states(sub))))
        return out


def _n_states(sub) -> int:
    if hasattr(sub, "n_states"):
        return int(sub.n_states)
    return int(np.prod(sub.shape))


def partitioned_vq(distortion, policy, partition: Partition, widths, n_codewords,
                   n_actions: int, lloyd_max_iterations: int = 100) -> PartitionedMap:
    """A partitioned VQ map: each slab blocked by ``widths[j]`` and clustered by PNN + Lloyd.

    ``distortion`` is d(s, a) per state (N, M). ``n_codewords[j]`` of None keeps slab j plain.
    A slab with a single action needs no VQ: it becomes the one-codeword map with one-cell
    blocks, ceil(log2 M) bits.
    """
    distortion = np.asarray(distortion, dtype=np.float64)
    policy = np.asarray(policy, dtype=np.int64)
    if distortion.shape != (partition.n_states, n_actions) or policy.shape != (partition.n_states,):
        raise ValueError(f"need distortion ({partition.n_states}, {n_actions}) and policy "
                         f"({partition.n_states},), got {distortion.shape} and {policy.shape}")
    if len(widths) != partition.n_parts or len(n_codewords) != partition.n_parts:
        raise ValueError(f"need widths and n_codewords for each of {partition.n_parts} slabs")
    submaps = []
    for j in range(partition.n_parts):
        states = partition.states(j)
        shape = partition.part_shape(j)
        actions = np.unique(policy[states])
        if actions.size == 1:
            blocking = Blocking(shape, (1,) * len(shape))
            submaps.append(VQMap(np.zeros(blocking.n_vectors, dtype=np.int64),
                                 actions.reshape(1, 1), blocking, n_actions))
            continue
        if n_codewords[j] is None:
            submaps.append(StateActionMap(policy[states], n_actions))
            continue
        blocking = Blocking(shape, tuple(widths[j]))
        table = blocking.vectors(distortion[states])
        c = min(int(n_codewords[j]), blocking.n_vectors)
        start = pnn(table, [c])[c]
        refined = lloyd(table, start.codebook, max_iterations=lloyd_max_iterations)
        submaps.append(VQMap.from_clustering(refined.clustering, blocking, n_actions))
    return PartitionedMap(partition, submaps)
