"""The puddle world (Sec. 2.3; Sutton 1996) and its discretisation.

World X = (0, 1)^2 inside a wall; goal X_f = (0.9, 1)^2; four actions that move 0.05 with
Gaussian noise of sigma = 0.01 on each axis (Eq. 2.13); reward -1 per step minus
400 * (distance into the puddle) (Eq. 2.14). Cells are sqrt(N) x sqrt(N) squares numbered
i = i_y sqrt(N) + i_x (Eq. 2.16); the grid's axes are (y, x), slowest first.

Transition probabilities are the closed form of App. A.1 (Eq. A.3), which factors into an
x-part and a y-part, so they are held as 1-D kernels (``SeparableGridMDP``); the mass that
would leave the world is moved onto wall cells by the rule of App. A.2.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import erfc, exp, floor, pi, sqrt

import numba
import numpy as np

from ..grid import Grid
from ..mdp import SeparableGridMDP, SparseMDP

SIGMA = 0.01
STEP = 0.05
PUDDLE_RADIUS = 0.1
PUDDLE_PENALTY = 400.0
GOAL_LOW = 0.9
# Action order fixes the bit codes of Fig. 2.12: a_left 00, a_right 01, a_down 10, a_up 11.
ACTIONS = ("left", "right", "down", "up")
CONTROLS = np.array([[-STEP, 0.0], [STEP, 0.0], [0.0, -STEP], [0.0, STEP]])  # (dx, dy)
# Puddle centre segments L1 and L2 as (x0, y0, x1, y1).
PUDDLE_SEGMENTS = np.array([[0.45, 0.4, 0.45, 0.8], [0.1, 0.75, 0.45, 0.75]])


@dataclass(frozen=True)
class PuddleParams:
    """Model constants; the defaults are the thesis's."""

    sigma: float = SIGMA
    step: float = STEP
    puddle_radius: float = PUDDLE_RADIUS
    puddle_penalty: float = PUDDLE_PENALTY
    goal_low: float = GOAL_LOW

    def controls(self) -> np.ndarray:
        return CONTROLS * (self.step / STEP)


def grid(n: int) -> Grid:
    """The N = n^2 cell grid, axes (y, x)."""
    if int(n) != n or n < 1:
        raise ValueError(f"n (cells per axis) must be a positive integer, got {n!r}")
    return Grid.uniform(("y", "x"), (0.0, 0.0), (1.0, 1.0), (int(n), int(n)))


# ----------------------------------------------------------------------------- reward
@numba.njit(cache=True)
def _segment_distance(px, py, x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    t = ((px - x0) * dx + (py - y0) * dy) / (dx * dx + dy * dy)
    t = min(1.0, max(0.0, t))
    ex, ey = px - (x0 + t * dx), py - (y0 + t * dy)
    return sqrt(ex * ex + ey * ey)


@numba.njit(cache=True)
def puddle_penalty(x, y, radius, factor):
    """400 * max(0.1 - l(x), 0) of Eq. 2.14, l = distance to the centre segments L1, L2."""
    # farther than the radius (and a rounding margin) from the segments' bounding box
    # [0.1, 0.45] x [0.4, 0.8]: no penalty, the same 0.0 as below (8 % of a simulation's CPU)
    reach = radius + 1e-9
    if x > 0.45 + reach or x < 0.1 - reach or y > 0.8 + reach or y < 0.4 - reach:
        return 0.0
    d = min(_segment_distance(x, y, 0.45, 0.4, 0.45, 0.8),
            _segment_distance(x, y, 0.1, 0.75, 0.45, 0.75))
    return factor * max(radius - d, 0.0)


@numba.njit(parallel=True, cache=True)
def _cell_penalties(n, k, radius, factor):
    out = np.empty(n * n)
    for s in numba.prange(n * n):
        iy, ix = s // n, s % n
        acc = 0.0
        for jy in range(k):
            y = (iy + (jy + 0.5) / k) / n
            for jx in range(k):
                x = (ix + (jx + 0.5) / k) / n
                acc += puddle_penalty(x, y, radius, factor)
        out[s] = acc / (k * k)
    return out


def cell_penalties(n: int, points_per_axis: int = 10, params: PuddleParams = PuddleParams()):
    """Mean puddle penalty over a k x k reticular pattern of points in each cell (Eq. 2.18)."""
    if points_per_axis < 1:
        raise ValueError(f"points_per_axis must be >= 1, got {points_per_axis}")
    return _cell_penalties(int(n), int(points_per_axis), params.puddle_radius,
                           params.puddle_penalty)


def final_states(n: int, params: PuddleParams = PuddleParams()) -> np.ndarray:
    """Cells lying inside X_f = (goal_low, 1)^2, as a boolean mask in flat-index order."""
    first = int(np.ceil(params.goal_low * n - 1e-9))
    inside = np.arange(n) >= first
    return (inside[:, None] & inside[None, :]).ravel()


# ----------------------------------------------------------------------------- transitions
def _G(z):
    """Antiderivative of the normal cdf, z Phi(z) + phi(z), for z <= 0 (accurate in the tail)."""
    return z * 0.5 * erfc(-z / sqrt(2.0)) + exp(-0.5 * z * z) / sqrt(2.0 * pi)


def axis_kernel(n: int, shift: float, sigma: float, eta: float):
    """1-D factor of Eq. A.3: P(land in interval i + d | uniform in interval i), cells 1/n.

    Returns (first offset, weights) of the offsets whose probability is at least ``eta``
    (a contiguous run: the kernel is unimodal) and the mass of those cut off.
    With t = (d w - shift)/sigma and h = w/sigma the probability is
    (sigma/w) * second difference of G at t - h, t, t + h, where G(z) = z Phi(z) + phi(z);
    G(z) = max(z, 0) + G(-|z|) keeps the tails free of cancellation.
    """
    w = 1.0 / n
    h = w / sigma
    reach = int(np.ceil((abs(shift) + 12.0 * sigma) / w)) + 2
    offsets = np.arange(-reach, reach + 1)

    def g(z):
        return max(z, 0.0) + _G(-abs(z))

    probs = np.empty(offsets.size)
    for k, d in enumerate(offsets):
        t = (d * w - shift) / sigma
        probs[k] = max(0.0, (sigma / w) * (g(t + h) - 2.0 * g(t) + g(t - h)))
    keep = np.flatnonzero(probs >= eta)
    if keep.size == 0:
        raise ValueError(f"eta = {eta} cuts every transition off")
    lo, hi = keep[0], keep[-1]
    weights = probs[lo:hi + 1].copy()
    weights[weights < eta] = 0.0  # unimodal, so this never happens; kept for safety
    return int(offsets[lo]), weights, float(1.0 - weights.sum())


@numba.njit(cache=True)
def wall_crossing(cx, cy, dx, dy, side_x, side_y):
    """Where the line (cx, cy) + t (dx, dy) leaves the unit square through the walls it crosses:
    (t at x = 0 or 1, t at y = 0 or 1), inf for an axis it stays inside. ``side_x``/``side_y``
    are +1 beyond 1, -1 below 0, 0 inside (App. A.2, step 1)."""
    t_x, t_y = np.inf, np.inf
    if side_x > 0:
        t_x = (1.0 - cx) / dx
    elif side_x < 0:
        t_x = (0.0 - cx) / dx
    if side_y > 0:
        t_y = (1.0 - cy) / dy
    elif side_y < 0:
        t_y = (0.0 - cy) / dy
    return t_x, t_y


@numba.njit(cache=True)
def wall_share(n, iy, ix, ty, tx):
    """App. A.2 for the out-of-world cell (ty, tx) reached from (iy, ix).

    Returns (cell1, share1, cell2, share2): the wall cells nearest the ends of a segment of
    length 1/n along the wall, centred where the line between cell centres meets the wall.
    """
    w = 1.0 / n
    cx, cy = (ix + 0.5) * w, (iy + 0.5) * w
    dx, dy = (tx - ix) * w, (ty - iy) * w
    t_x, t_y = wall_crossing(cx, cy, dx, dy, (tx >= n) - (tx < 0), (ty >= n) - (ty < 0))
    if t_x <= t_y:  # vertical wall x = 0 or 1: the segment runs along y
        c1, p1, c2, p2 = _split_unit_segment((cy + t_x * dy) * n, n)
        col = n - 1 if tx >= n else 0
        return c1 * n + col, p1, c2 * n + col, p2
    c1, p1, c2, p2 = _split_unit_segment((cx + t_y * dx) * n, n)
    row = n - 1 if ty >= n else 0
    return row * n + c1, p1, row * n + c2, p2


@numba.njit(cache=True)
def _split_unit_segment(m, n):
    """Cells (along a wall, in cell units) under the segment [m - 1/2, m + 1/2], and shares.

    It covers at most two cells; the share of each is its overlap. Cells beyond a corner are
    the nearest in the world (App. A.2 step 3).
    """
    r = int(floor(m))
    if m - r >= 0.5:
        r1, r2 = r, r + 1
    else:
        r1, r2 = r - 1, r
    share1 = r2 + 0.5 - m
    r1 = min(n - 1, max(0, r1))
    r2 = min(n - 1, max(0, r2))
    if r1 == r2:
        return r1, 1.0, r1, 0.0
    return r1, share1, r2, 1.0 - share1


@numba.njit(cache=True)
def _boundary_pass(n, kxo, kxw, kyo, kyw, terminal, fill, counts, indptr, succ, prob):
    N, M = n * n, kxo.size
    Lx, Ly = kxw.shape[1], kyw.shape[1]
    mark = np.full(N, -1, dtype=np.int64)
    acc = np.zeros(N)
    for s in range(N):
        if terminal[s]:
            continue
        iy, ix = s // n, s % n
        for a in range(M):
            if (ix + kxo[a] >= 0 and ix + kxo[a] + Lx <= n
                    and iy + kyo[a] >= 0 and iy + kyo[a] + Ly <= n):
                continue  # the whole kernel lands inside the world
            r = s * M + a
            c = 0
            for jy in range(Ly):
                ty = iy + kyo[a] + jy
                for jx in range(Lx):
                    tx = ix + kxo[a] + jx
                    if 0 <= tx < n and 0 <= ty < n:
                        continue
                    p = kyw[a, jy] * kxw[a, jx]
                    if p == 0.0:
                        continue
                    t1, p1, t2, p2 = wall_share(n, iy, ix, ty, tx)
                    for k in range(2):
                        t, share = (t1, p1) if k == 0 else (t2, p2)
                        if share <= 0.0:
                            continue
                        if mark[t] != r:
                            mark[t] = r
                            if fill:
                                succ[indptr[r] + c] = t
                                acc[t] = 0.0
                            c += 1
                        if fill:
                            acc[t] += share * p
            if fill:
                for k in range(indptr[r], indptr[r] + c):
                    prob[k] = acc[succ[k]]
            else:
                counts[r] = c


def _boundary_rows(n, kxo, kxw, kyo, kyw, terminal):
    """CSR over rows s*M + a of the out-of-world mass after the wall rule (App. A.2)."""
    counts = np.zeros(n * n * kxo.size, dtype=np.int64)
    none_i, none_s, none_p = np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1)
    _boundary_pass(n, kxo, kxw, kyo, kyw, terminal, False, counts, none_i, none_s, none_p)
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    succ = np.empty(indptr[-1], dtype=np.int32)
    prob = np.empty(indptr[-1])
    _boundary_pass(n, kxo, kxw, kyo, kyw, terminal, True, counts, indptr, succ, prob)
    return indptr, succ, prob


def build_model(n: int, eta: float = 1e-7, renormalise: bool = True,
                reward_points_per_axis: int = 10,
                params: PuddleParams = PuddleParams()) -> SeparableGridMDP:
    """The puddle-world MDP on n x n cells as 1-D kernels plus wall rows.

    ``eta`` cuts off kernel offsets whose 1-D probability is below it (the noise is
    separable, so the cut-off is applied per axis); the removed mass is recorded in
    ``dropped`` and, with ``renormalise``, the rest is scaled back to 1.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be a positive integer, got {n}")
    if not 0 < eta < 0.5:
        raise ValueError(f"eta must lie in (0, 0.5), got {eta}")
    controls = params.controls()
    kernels = []
    for axis in (0, 1):  # x, then y
        ks = [axis_kernel(n, controls[a, axis], params.sigma, eta) for a in range(len(ACTIONS))]
        length = max(w.size for _, w, _ in ks)
        offs = np.array([o for o, _, _ in ks], dtype=np.int64)
        W = np.zeros((len(ks), length))
        for a, (_, w, _) in enumerate(ks):
            W[a, :w.size] = w
        kernels.append((offs, W))
    (kxo, kxw), (kyo, kyw) = kernels
    kept = kxw.sum(axis=1) * kyw.sum(axis=1)
    if renormalise:
        kxw = kxw / kxw.sum(axis=1, keepdims=True)
        kyw = kyw / kyw.sum(axis=1, keepdims=True)
    terminal = final_states(n, params)
    indptr, succ, prob = _boundary_rows(n, kxo, kxw, kyo, kyw, terminal)
    reward = -1.0 - cell_penalties(n, reward_points_per_axis, params)
    M = len(ACTIONS)
    return SeparableGridMDP(
        (n, n), kxo, kxw, kyo, kyw, indptr, succ, prob,
        reward=np.repeat(reward[:, None], M, axis=1), terminal=terminal, terminal_value=0.0,
        dropped=np.broadcast_to(1.0 - kept, (n * n, M)).copy())


def build_mdp(n: int, **kwargs) -> SparseMDP:
    """The same MDP with every row materialised (fine up to n ~ 100)."""
    return build_model(n, **kwargs).to_sparse()
