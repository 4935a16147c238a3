"""Rectangular grids over continuous state spaces.

Axes are ordered slowest first, so the flat index of a cell is the thesis's: for the
puddle world, axes (y, x) give i = i_y * sqrt(N) + i_x (Eq. 2.16); for the Acrobot,
(theta1, theta2, dtheta1, dtheta2) give Eq. 5.5.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Axis:
    """One axis: interval edges (increasing, possibly uneven) and whether it wraps."""

    name: str
    edges: np.ndarray
    periodic: bool = False

    def __post_init__(self):
        edges = np.asarray(self.edges, dtype=np.float64)
        if edges.ndim != 1 or edges.size < 2:
            raise ValueError(f"axis {self.name!r}: edges must be a 1-D array of at least 2 values")
        if not np.all(np.diff(edges) > 0):
            raise ValueError(f"axis {self.name!r}: edges must be strictly increasing")
        object.__setattr__(self, "edges", edges)

    @property
    def size(self) -> int:
        return self.edges.size - 1

    @property
    def low(self) -> float:
        return float(self.edges[0])

    @property
    def high(self) -> float:
        return float(self.edges[-1])

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.edges)

    @property
    def centers(self) -> np.ndarray:
        return 0.5 * (self.edges[:-1] + self.edges[1:])

    @property
    def is_uniform(self) -> bool:
        w = self.widths
        return bool(np.allclose(w, w[0], rtol=1e-12, atol=0.0))

    def interval(self, x, search: bool = False) -> np.ndarray:
        """Interval index of each coordinate; -1 / size for points below / above the axis.

        Periodic axes wrap first. Uniform axes use floor((x - low) / width) as the thesis's
        formulas do (Eq. 2.15); uneven ones, and every axis with ``search``, a binary search
        over the edges (the RoboCup simulators' ``interval``: the two rules differ within
        rounding below an edge, where floor(...) can round up into the upper cell).
        """
        x = np.asarray(x, dtype=np.float64)
        if self.periodic:
            span = self.high - self.low
            x = self.low + np.mod(x - self.low, span)
        if self.is_uniform and not search:
            # floor((x - low) * cells / span): exactly floor(x sqrt N) of Eq. 2.15 on (0, 1)
            idx = np.floor((x - self.low) * (self.size / (self.high - self.low))).astype(np.int64)
        else:
            idx = np.searchsorted(self.edges, x, side="right").astype(np.int64) - 1
        below, above = x < self.low, x >= self.high
        idx = np.where(below, -1, np.where(above, self.size, idx))
        if self.periodic:  # rounding at the top edge
            idx = np.clip(idx, 0, self.size - 1)
        return idx


@dataclass(frozen=True)
class Grid:
    """A product of axes; cell i has multi-index unravel(i), the last axis fastest."""

    axes: tuple[Axis, ...]
    _strides: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        axes = tuple(self.axes)
        if not axes:
            raise ValueError("a grid needs at least one axis")
        names = [a.name for a in axes]
        if len(set(names)) != len(names):
            raise ValueError(f"axis names must be unique, got {names}")
        object.__setattr__(self, "axes", axes)
        shape = np.array([a.size for a in axes], dtype=np.int64)
        strides = np.ones(len(axes), dtype=np.int64)
        for k in range(len(axes) - 2, -1, -1):
            strides[k] = strides[k + 1] * shape[k + 1]
        object.__setattr__(self, "_strides", strides)

    @classmethod
    def uniform(cls, names, lows, highs, counts, periodic=None) -> "Grid":
        periodic = periodic or [False] * len(names)
        return cls(tuple(
            Axis(nm, np.linspace(lo, hi, c + 1), bool(p))
            for nm, lo, hi, c, p in zip(names, lows, highs, counts, periodic)
        ))

    @property
    def ndim(self) -> int:
        return len(self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    @property
    def strides(self) -> np.ndarray:
        return self._strides.copy()

    def ravel(self, multi) -> np.ndarray:
        """Flat index of multi-indices given as an array (..., ndim)."""
        multi = np.asarray(multi, dtype=np.int64)
        if multi.shape[-1] != self.ndim:
            raise ValueError(f"multi-index needs {self.ndim} components, got {multi.shape[-1]}")
        if np.any(multi < 0) or np.any(multi >= np.array(self.shape)):
            raise ValueError("multi-index outside the grid")
        return multi @ self._strides

    def unravel(self, index) -> np.ndarray:
        """Multi-indices (..., ndim) of flat indices."""
        index = np.asarray(index, dtype=np.int64)
        if np.any(index < 0) or np.any(index >= self.n_states):
            raise ValueError(f"state index outside 0..{self.n_states - 1}")
        out = np.empty(index.shape + (self.ndim,), dtype=np.int64)
        rest = index.copy()
        for k, s in enumerate(self._strides):
            out[..., k], rest = np.divmod(rest, s)
        return out

    def index(self, points, clip: bool = False) -> np.ndarray:
        """Flat index of the cell holding each point (..., ndim), axes in grid order.

        Points outside the grid give -1 unless ``clip`` puts them in the nearest cell (a point
        on the upper wall of the puddle world, for one).
        """
        points = np.asarray(points, dtype=np.float64)
        if points.shape[-1] != self.ndim:
            raise ValueError(f"points need {self.ndim} coordinates, got {points.shape[-1]}")
        flat = np.zeros(points.shape[:-1], dtype=np.int64)
        outside = np.zeros(points.shape[:-1], dtype=bool)
        for k, axis in enumerate(self.axes):
            idx = axis.interval(points[..., k])
            if clip:
                idx = np.clip(idx, 0, axis.size - 1)
            else:
                outside |= (idx < 0) | (idx >= axis.size)
            flat += np.clip(idx, 0, axis.size - 1) * self._strides[k]
        return np.where(outside, -1, flat)

    def centers(self) -> np.ndarray:
        """Centre of every cell, (n_states, ndim), in flat-index order."""
        mesh = np.meshgrid(*[a.centers for a in self.axes], indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def bounds(self, index) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners (..., ndim) of cells."""
        multi = self.unravel(index)
        lo = np.stack([a.edges[multi[..., k]] for k, a in enumerate(self.axes)], axis=-1)
        hi = np.stack([a.edges[multi[..., k] + 1] for k, a in enumerate(self.axes)], axis=-1)
        return lo, hi

    def to_dict(self) -> dict:
        return {"axes": [{"name": a.name, "edges": a.edges.tolist(), "periodic": a.periodic}
                         for a in self.axes]}

    @classmethod
    def from_dict(cls, d: dict) -> "Grid":
        return cls(tuple(Axis(a["name"], np.asarray(a["edges"]), bool(a["periodic"]))
                         for a in d["axes"]))
