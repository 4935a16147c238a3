"""Discretisation and transitions of the Acrobot height task (thesis Sec. 5.3.1, Table 5.3).

A grid has n1 x n2 angle intervals over [0, 360) deg and k1 x k2 velocity intervals over
[-720, 720] x [-1620, 1620] deg/s (the normal map: 36, 36, 144, 324, 10 deg or deg/s each).
The state index is Eq. 5.5, i = ((i1 n2 + i2) k1 + j1) k2 + j2.

Mirror symmetry (Sec. 5.3.1): torque tau at x is torque -tau at -x. The interval
[w i, w (i + 1)] of an angle maps to [360 - w (i + 1), 360 - w i], interval n - 1 - i, and the
velocity interval j to k - 1 - j, so cell (i1, i2, j1, j2) mirrors onto
(n1 - 1 - i1, n2 - 1 - i2, k1 - 1 - j1, k2 - 1 - j2). Only cells with i1 < n1 / 2 (theta1 <
180 deg) are stored: 18 x 36 x 144 x 324 = 30,233,088 for the normal map. A successor in the
other half is stored as its mirror cell (the value function is symmetric), and the map read at
a state with theta1 >= 180 deg is the mirror cell's torque negated.

Transitions (Eq. 5.6): four samples per cell, the angles at the interval medians and the
velocities at the four combinations of the interval ends; each is integrated over the decision
interval (0.2 s) by RK4 in ``substeps`` steps (1 as the thesis reads: NOTES.md); the cell
holding the end point is a successor with P = 1/4. A sample whose velocity leaves the domain
is the failure state (V = -1000 s). Final (success) cells are those whose whole (theta1,
theta2) rectangle has y2 >= h (Eq. 5.3, ``final_rule="whole"``); the minimum of y2 over the
rectangle is found exactly (corners, and the edge and interior stationary points).

With 20 deg angle cells on both axes (coarse map b) no cell has y2 >= 1.9 everywhere (the
best, [160, 180] x [0, 20] deg, dips to 1.879 m at its corner), so under that reading the map
has no goal at all, while the thesis evaluates coarse map b (18.0 s on average). For such grids
``final_rule="centre"`` makes a cell final when y2 >= h at its median angles, the point the
transitions sample; it is a reading chosen to make the thesis's coarse map b exist, and the
default stays "whole".
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from math import pi

import numba
import numpy as np

from ..mdp.fanout import FAILURE, FanoutMDP
from .acrobot import DECISION_INTERVAL, HEIGHT, TORQUES, VELOCITY_LIMITS, AcrobotParams, height, rk4

FAILURE_VALUE = -1000.0        # s, V of S_failure (Sec. 5.3.1)
STEP_REWARD = -DECISION_INTERVAL   # Eq. 5.7: -0.2 s a decision
TIE_ORDER = (1, 0, 2)          # tau = 0 first on ties, then -1, +1 (NOTES.md)
FINAL_RULES = ("whole", "centre")


@dataclass(frozen=True)
class AcrobotGrid:
    """Intervals per axis: theta1, theta2 over [0, 360) deg; velocities over their domain."""

    n_theta1: int = 36
    n_theta2: int = 36
    n_dtheta1: int = 144
    n_dtheta2: int = 324
    velocity_limits: tuple = VELOCITY_LIMITS     # rad/s
    final_rule: str = "whole"                    # or "centre": see the module docstring

    def __post_init__(self):
        if self.final_rule not in FINAL_RULES:
            raise ValueError(f"final_rule must be one of {FINAL_RULES}, got {self.final_rule!r}")
        for name in ("n_theta1", "n_theta2", "n_dtheta1", "n_dtheta2"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be positive")
        if self.n_theta1 % 2:
            raise ValueError(f"n_theta1 must be even for the mirror symmetry, got {self.n_theta1}")

    @property
    def shape(self) -> tuple:
        """Stored cells (theta1 < 180 deg), slowest axis first (Eq. 5.5)."""
        return (self.n_theta1 // 2, self.n_theta2, self.n_dtheta1, self.n_dtheta2)

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_states_full(self) -> int:
        return 2 * self.n_states

    @property
    def slice_size(self) -> int:
        """States of one (theta1, theta2) slice: N_eps of Eq. 5.9-5.10."""
        return self.n_dtheta1 * self.n_dtheta2

    def widths(self) -> np.ndarray:
        """Interval widths (rad, rad, rad/s, rad/s)."""
        v1, v2 = self.velocity_limits
        return np.array([2 * pi / self.n_theta1, 2 * pi / self.n_theta2,
                         2 * v1 / self.n_dtheta1, 2 * v2 / self.n_dtheta2])

    def to_dict(self) -> dict:
        return {"n_theta1": self.n_theta1, "n_theta2": self.n_theta2,
                "n_dtheta1": self.n_dtheta1, "n_dtheta2": self.n_dtheta2,
                "velocity_limits": list(self.velocity_limits), "final_rule": self.final_rule}


# the maps of Sec. 5.3.4: twice or half the intervals on some axes
GRIDS = {
    "normal": AcrobotGrid(),
    "dense_a": AcrobotGrid(72, 36, 144, 324),
    "dense_b": AcrobotGrid(72, 72, 144, 324),
    "dense_c": AcrobotGrid(72, 72, 288, 324),
    "coarse_a": AcrobotGrid(18, 36, 144, 324),
    "coarse_b": AcrobotGrid(18, 18, 144, 324, final_rule="centre"),
}


# ----------------------------------------------------------------------------- cells
@numba.njit(cache=True, inline="always")
def _wrap(theta):
    t = theta % (2 * pi)
    return 0.0 if t >= 2 * pi else t


@numba.njit(cache=True, inline="always")
def _interval(u, width, n):
    k = int(np.floor(u / width))
    return min(max(k, 0), n - 1)


@numba.njit(cache=True)
def cell_index(th1, th2, dth1, dth2, n1, n2, k1, k2, v1, v2):
    """(stored index, mirrored) of the cell holding a state; index FAILURE out of the domain.
    A velocity exactly on the domain's edge is inside (the closed intervals of Table 5.3)."""
    if abs(dth1) > v1 or abs(dth2) > v2:
        return FAILURE, False
    i1 = _interval(_wrap(th1), 2 * pi / n1, n1)
    i2 = _interval(_wrap(th2), 2 * pi / n2, n2)
    j1 = _interval(dth1 + v1, 2 * v1 / k1, k1)
    j2 = _interval(dth2 + v2, 2 * v2 / k2, k2)
    mirrored = i1 >= n1 // 2
    if mirrored:
        i1, i2, j1, j2 = n1 - 1 - i1, n2 - 1 - i2, k1 - 1 - j1, k2 - 1 - j2
    return ((i1 * n2 + i2) * k1 + j1) * k2 + j2, mirrored


def cell_of(grid: AcrobotGrid, states) -> tuple[np.ndarray, np.ndarray]:
    """Stored index and mirror flag of each state (..., 4) in radians."""
    x = np.asarray(states, dtype=np.float64).reshape(-1, 4)
    idx = np.empty(len(x), dtype=np.int64)
    mir = np.empty(len(x), dtype=np.bool_)
    v1, v2 = grid.velocity_limits
    for r in range(len(x)):
        idx[r], mir[r] = cell_index(x[r, 0], x[r, 1], x[r, 2], x[r, 3], grid.n_theta1, grid.n_theta2,
                               grid.n_dtheta1, grid.n_dtheta2, v1, v2)
    return idx, mir


def mirror_cell(grid: AcrobotGrid, i1, i2, j1, j2):
    """The full-grid cell that (i1, i2, j1, j2) maps onto under x -> -x."""
    return (grid.n_theta1 - 1 - np.asarray(i1), grid.n_theta2 - 1 - np.asarray(i2),
            grid.n_dtheta1 - 1 - np.asarray(j1), grid.n_dtheta2 - 1 - np.asarray(j2))


def _min_height(a0, a1, b0, b1, params: AcrobotParams) -> float:
    """min of y2 = -l1 cos t1 - l2 cos(t1 + t2) over [a0, a1] x [b0, b1] (exact).

    Candidates: the corners; on an edge t1 = const the stationary points of -cos(t1 + t2)
    (t1 + t2 = 0 mod pi), on an edge t2 = const those of the sum; inside, both sin t1 = 0 ...
    the interior stationary points have sin(t1 + t2) = 0 and sin t1 = 0."""
    cand = []
    t1s, t2s = [a0, a1], [b0, b1]
    for k in range(-2, 4):                      # t1 = k pi inside the interval
        if a0 < k * pi < a1:
            t1s.append(k * pi)
    for t1 in t1s:
        ext = [b0, b1] + [k * pi - t1 for k in range(-2, 6) if b0 < k * pi - t1 < b1]
        cand += [(t1, t2) for t2 in ext]
    for t2 in t2s:
        # d/dt1 of y2: l1 sin t1 + l2 sin(t1 + t2) = 0, solved on a fine grid and refined
        g = np.linspace(a0, a1, 257)
        f = params.l1 * np.sin(g) + params.l2 * np.sin(g + t2)
        for r in np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:])):
            lo, hi = g[r], g[r + 1]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                fm = params.l1 * np.sin(mid) + params.l2 * np.sin(mid + t2)
                if np.sign(fm) == np.sign(params.l1 * np.sin(lo) + params.l2 * np.sin(lo + t2)):
                    lo = mid
                else:
                    hi = mid
            cand.append((0.5 * (lo + hi), t2))
    t = np.array(cand)
    return float(height(t[:, 0], t[:, 1], params).min())


def success_cells(grid: AcrobotGrid, h: float = HEIGHT, params: AcrobotParams | None = None
                  ) -> np.ndarray:
    """(n_theta1, n_theta2) bool over the full angle grid: y2 >= h on the whole cell (or at its
    median angles, ``grid.final_rule == "centre"``)."""
    return _success_cells(grid.n_theta1, grid.n_theta2, grid.final_rule, float(h),
                          params or AcrobotParams()).copy()


# the exact minimum takes ~2 ms a cell in Python; the transitions and every map's evaluation
# ask for the same grid's cells, so each (grid, h, params) is worked out once per process
@lru_cache(maxsize=32)
def _success_cells(n_theta1, n_theta2, final_rule, h, params) -> np.ndarray:
    w1, w2 = 2 * pi / n_theta1, 2 * pi / n_theta2
    if final_rule == "centre":
        c1, c2 = np.meshgrid((np.arange(n_theta1) + 0.5) * w1,
                             (np.arange(n_theta2) + 0.5) * w2, indexing="ij")
        return height(c1, c2, params) >= h
    out = np.zeros((n_theta1, n_theta2), dtype=bool)
    for i1 in range(n_theta1):
        for i2 in range(n_theta2):
            out[i1, i2] = _min_height(i1 * w1, (i1 + 1) * w1, i2 * w2, (i2 + 1) * w2, params) >= h
    return out


def terminal_mask(grid: AcrobotGrid, h: float = HEIGHT, params: AcrobotParams | None = None
                  ) -> np.ndarray:
    """Final states of the stored half, in Eq. 5.5 order."""
    ok = success_cells(grid, h, params)[: grid.n_theta1 // 2]
    return np.repeat(ok.ravel(), grid.slice_size)


# ----------------------------------------------------------------------------- transitions
@numba.njit(parallel=True, cache=True)
def _successor_block(first, count, n1, n2, k1, k2, v1, v2, torques, dt, substeps, p, terminal,
                     out):
    """Successors of stored states first .. first + count - 1 into out (count, M, 4)."""
    w1, w2 = 2 * pi / n1, 2 * pi / n2
    wv1, wv2 = 2 * v1 / k1, 2 * v2 / k2
    for r in numba.prange(count):
        s = first + r
        if terminal[s]:
            for a in range(torques.size):
                for c in range(4):
                    out[r, a, c] = s         # never backed up; kept in range
            continue
        j2 = s % k2
        j1 = (s // k2) % k1
        i2 = (s // (k1 * k2)) % n2
        i1 = s // (n2 * k1 * k2)
        th1 = (i1 + 0.5) * w1
        th2 = (i2 + 0.5) * w2
        for a in range(torques.size):
            for c in range(4):
                dth1 = -v1 + (j1 + (c >> 1)) * wv1      # interval ends: (lo, lo) (lo, hi) (hi, lo) (hi, hi)
                dth2 = -v2 + (j2 + (c & 1)) * wv2
                x1, x2, x3, x4 = rk4(th1, th2, dth1, dth2, torques[a], dt, substeps, p)
                out[r, a, c] = cell_index(x1, x2, x3, x4, n1, n2, k1, k2, v1, v2)[0]


def successors(grid: AcrobotGrid, first: int, count: int, terminal, params=None,
               dt: float = DECISION_INTERVAL, substeps: int = 1) -> np.ndarray:
    """int32 (count, 3, 4) successor block of stored states first .. first + count - 1."""
    params = params or AcrobotParams()
    out = np.empty((int(count), len(TORQUES), 4), dtype=np.int32)
    v1, v2 = grid.velocity_limits
    _successor_block(int(first), int(count), grid.n_theta1, grid.n_theta2, grid.n_dtheta1,
                     grid.n_dtheta2, float(v1), float(v2), np.asarray(TORQUES, np.float64),
                     float(dt), int(substeps), params.as_array(),
                     np.ascontiguousarray(terminal, dtype=np.bool_), out)
    return out


def build_mdp(grid: AcrobotGrid, h: float = HEIGHT, params=None, dt: float = DECISION_INTERVAL,
              substeps: int = 1) -> FanoutMDP:
    """The whole stored MDP in memory (use the workflow's chunked build for the big grids)."""
    terminal = terminal_mask(grid, h, params)
    succ = successors(grid, 0, grid.n_states, terminal, params, dt, substeps)
    return FanoutMDP(succ, np.full(len(TORQUES), STEP_REWARD), terminal, 0.0, FAILURE_VALUE)


# ----------------------------------------------------------------------------- reading the map
def torque_index(grid: AcrobotGrid, policy, states) -> np.ndarray:
    """Action index (into TORQUES) of the stored ``policy`` at states (..., 4): the mirror
    cell's torque negated for theta1 >= 180 deg. States out of the velocity domain get -1."""
    idx, mir = cell_of(grid, states)
    out = np.full(idx.shape, -1, dtype=np.int64)
    ok = idx >= 0
    a = np.asarray(policy)[idx[ok]]
    out[ok] = np.where(mir[ok], len(TORQUES) - 1 - a, a)      # -tau: index 2 - a
    return out
