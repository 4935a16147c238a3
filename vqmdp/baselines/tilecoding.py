"""Tile coding of the puddle world's value function by five tilings (Sec. 2.4.2, Fig. 2.14, 2.15).

S_0 divides each axis into sqrt(N_tile) intervals of width w = 1/sqrt(N_tile); S_2 .. S_5 are the
same lattice shifted by k w / 5 (k = 1 .. 4) on both axes, so together the five divide every cell
of S_0 into 5 x 5 = 25 equal pseudo cells (thesis lines 861-862). A shifted lattice needs one
more interval per axis to cover the world: its first and last cells are cut by the wall (widths
(1 - k/5) w and (k/5) w). Shifting by -k w/5 or +k w/5 gives the same four tilings. The shift of
each tiling is a parameter (fractions of a cell per axis), the thesis's diagonal ones by default.

Value iteration runs on each tiling separately (line 867), each tiling being a grid MDP of the
puddle world in its own right, with the transitions of Eq. 2.17 computed in closed form on its
(uneven) cells and the wall rule of App. A.2 (cells that straddle the edge of X_f: see
``layer_final_states``); the agent reads the mean of the five values of the
cells holding a point (the superposition of Fig. 2.15) and needs
L = {N_tile + 4 (sqrt(N_tile) + 1)^2} z bits (Eq. 2.22).

``vqmdp.tasks.puddle.build_model`` only builds uniform n x n grids, so ``build_layer_mdp`` builds
a ``SparseMDP`` for any rectangular cells from the same closed form (App. A.1, per axis) and the
same wall rule generalised to uneven cells (App. A.2, steps 3-5 read as: each wall cell takes the
share of the wall segment p1 p2 that it is nearest to, the segment being one nominal cell width
long). On a uniform grid it gives the rows of ``build_model`` (tested).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from math import ceil, erfc, exp, pi, sqrt

import numba
import numpy as np

from .. import dp
from ..mdp import SparseMDP
from ..tasks.puddle import ACTIONS, PuddleParams, puddle_penalty, wall_crossing
from .valuefn import ValueFunction, make_value_function

# S_0, S_2, S_3, S_4, S_5 (the thesis names them so): shifts in cells along (x, y)
THESIS_SHIFTS = ((0.0, 0.0), (0.2, 0.2), (0.4, 0.4), (0.6, 0.6), (0.8, 0.8))
LAYER_NAMES = ("S_0", "S_2", "S_3", "S_4", "S_5")


def tile_size_bits(n_tile: int, z: int) -> int:
    """Eq. 2.22: L = {N_tile + 4 (sqrt(N_tile) + 1)^2} z, with sqrt(N_tile) = n_tile."""
    n = int(n_tile)
    return (n * n + 4 * (n + 1) ** 2) * int(z)


def layer_edges(n: int, shift: float) -> np.ndarray:
    """Interval edges on [0, 1] of an axis of n cells of width 1/n shifted by -shift cells.

    shift = 0 gives the n intervals of S_0; 0 < shift < 1 gives n + 1, the first of width
    (1 - shift)/n and the last of width shift/n.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be a positive integer, got {n}")
    shift = float(shift)
    if not 0.0 <= shift < 1.0:
        raise ValueError(f"shift must lie in [0, 1) cells, got {shift}")
    if shift == 0.0:
        return np.arange(n + 1) / n
    return np.concatenate([[0.0], (np.arange(1, n + 1) - shift) / n, [1.0]])


# ----------------------------------------------------------------------------- axis kernels
@numba.njit(cache=True)
def _g(z):
    """G(z) = z Phi(z) + phi(z), the antiderivative of the normal cdf, as max(z, 0) + G(-|z|)."""
    m = -abs(z)
    return max(z, 0.0) + m * 0.5 * erfc(-m / sqrt(2.0)) + exp(-0.5 * m * m) / sqrt(2.0 * pi)


@numba.njit(cache=True)
def _interval_prob(a, b, c, d, u, sigma):
    """P(x + u + sigma e in [c, d)) for x uniform on [a, b), e ~ N(0, 1) (Eq. 2.17 per axis).

    Integrating Phi((d - x - u)/sigma) - Phi((c - x - u)/sigma) over x gives sigma/(b - a) times
    a combination of G at four points (App. A.1's Eq. A.3 in terms of G); sigma = 0 is the
    overlap of [a + u, b + u) with [c, d).
    """
    if sigma <= 0.0:
        return max(0.0, min(b + u, d) - max(a + u, c)) / (b - a)
    s = sigma
    p = (s / (b - a)) * (_g((d - a - u) / s) - _g((d - b - u) / s)
                         - _g((c - a - u) / s) + _g((c - b - u) / s))
    return max(0.0, p)


@numba.njit(cache=True)
def _axis_probs(edges, t_lo, t_hi, shifts, sigma, P):
    M, m, T = P.shape
    for a in range(M):
        for i in range(m):
            for j in range(T):
                P[a, i, j] = _interval_prob(edges[i], edges[i + 1], t_lo[j], t_hi[j],
                                            shifts[a], sigma)


def axis_table(edges, width: float, shifts, sigma: float, eta: float, renormalise: bool):
    """1-D transition table of one axis, every action and source interval.

    Targets are the in-world intervals plus R intervals of width ``width`` beyond each wall
    (the out-of-world cells s' of App. A.2; on a uniform grid they continue the lattice).
    Returns (P (M, m, m + 2R), R, target centres, kept mass (M, m), first, stop (M, m)):
    target j is virtual interval R - 1 - j below the wall for j < R, cell j - R of the axis
    for R <= j < R + m, above the wall after that. Entries below ``eta`` are cut, as
    ``tasks.puddle.axis_kernel`` does, and the rest renormalised on request.
    """
    edges = np.ascontiguousarray(edges, dtype=np.float64)
    shifts = np.ascontiguousarray(shifts, dtype=np.float64)
    m = edges.size - 1
    R = int(ceil((np.abs(shifts).max() + 12.0 * sigma) / width)) + 2
    below = -np.arange(R, 0, -1) * width          # lower ends of the R virtual cells below
    t_lo = np.concatenate([below, edges[:-1], 1.0 + np.arange(R) * width])
    t_hi = np.concatenate([below + width, edges[1:], 1.0 + np.arange(1, R + 1) * width])
    P = np.empty((shifts.size, m, m + 2 * R))
    _axis_probs(edges, t_lo, t_hi, shifts, float(sigma), P)
    P[P < eta] = 0.0
    kept = P.sum(axis=2)
    if np.any(kept == 0.0):
        raise ValueError(f"eta = {eta} cuts every transition of a row off")
    if renormalise:
        P /= kept[:, :, None]
    nz = P > 0.0
    first = np.argmax(nz, axis=2).astype(np.int64)
    stop = (P.shape[2] - np.argmax(nz[:, :, ::-1], axis=2)).astype(np.int64)
    return P, R, 0.5 * (t_lo + t_hi), kept, first, stop


# ----------------------------------------------------------------------------- rows
@numba.njit(cache=True)
def _add(t, p, r, c, mark, acc, succ, base, fill):
    if mark[t] != r:
        mark[t] = r
        if fill:
            succ[base + c] = t
            acc[t] = 0.0
        c += 1
    if fill:
        acc[t] += p
    return c


@numba.njit(cache=True)
def _layer_pass(xe, ye, width, Rx, Ry, Px, Py, fx, sx, fy, sy, tcx, tcy, terminal, fill,
                counts, indptr, succ, prob):
    """Count (fill=False) or write the distinct successors of every row s * M + a.

    In-world mass is the product of the axis tables; mass landing in an out-of-world cell
    goes to the wall cells by App. A.2, generalised to uneven cells.
    """
    mx, my = xe.size - 1, ye.size - 1
    N, M = mx * my, Px.shape[0]
    mark = np.full(N, -1, dtype=np.int64)
    acc = np.zeros(N)
    for s in range(N):
        if terminal[s]:
            continue
        iy, ix = s // mx, s % mx
        cx, cy = 0.5 * (xe[ix] + xe[ix + 1]), 0.5 * (ye[iy] + ye[iy + 1])
        for a in range(M):
            r = s * M + a
            base = indptr[r] if fill else 0
            c = 0
            for jy in range(fy[a, iy], sy[a, iy]):
                py = Py[a, iy, jy]
                if py == 0.0:
                    continue
                ty = jy - Ry
                for jx in range(fx[a, ix], sx[a, ix]):
                    px = Px[a, ix, jx]
                    if px == 0.0:
                        continue
                    tx = jx - Rx
                    p = py * px
                    if 0 <= tx < mx and 0 <= ty < my:
                        c = _add(ty * mx + tx, p, r, c, mark, acc, succ, base, fill)
                        continue
                    # step 1: where the line between the centres of s and s' meets a wall
                    dx, dy = tcx[jx] - cx, tcy[jy] - cy
                    t_x, t_y = wall_crossing(cx, cy, dx, dy, (tx >= mx) - (tx < 0),
                                             (ty >= my) - (ty < 0))
                    vertical = t_x <= t_y  # a vertical wall: the segment runs along y
                    if vertical:
                        mid, e, fixed = cy + t_x * dy, ye, (mx - 1 if tx >= mx else 0)
                    else:
                        mid, e, fixed = cx + t_y * dx, xe, (my - 1 if ty >= my else 0)
                    # steps 2-5: a segment one cell width long; each wall cell takes the part
                    # nearest to it (cells beyond a corner: the corner cell)
                    lo, hi = mid - 0.5 * width, mid + 0.5 * width
                    ne = e.size - 1
                    j0 = min(ne - 1, max(0, np.searchsorted(e, lo, side="right") - 1))
                    j1 = min(ne - 1, max(0, np.searchsorted(e, hi, side="right") - 1))
                    for j in range(j0, j1 + 1):
                        a_ = -np.inf if j == 0 else e[j]
                        b_ = np.inf if j == ne - 1 else e[j + 1]
                        share = (min(hi, b_) - max(lo, a_)) / width
                        if share <= 0.0:
                            continue
                        t = j * mx + fixed if vertical else fixed * mx + j
                        c = _add(t, share * p, r, c, mark, acc, succ, base, fill)
            if fill:
                for k in range(indptr[r], indptr[r] + c):
                    prob[k] = acc[succ[k]]
            else:
                counts[r] = c


@numba.njit(parallel=True, cache=True)
def _cell_penalties(xe, ye, k, radius, factor):
    """Mean penalty over a k x k reticular pattern in every (possibly cut) cell (Eq. 2.18)."""
    mx, my = xe.size - 1, ye.size - 1
    out = np.empty(mx * my)
    for s in numba.prange(mx * my):
        iy, ix = s // mx, s % mx
        acc = 0.0
        for jy in range(k):
            y = ye[iy] + (jy + 0.5) / k * (ye[iy + 1] - ye[iy])
            for jx in range(k):
                x = xe[ix] + (jx + 0.5) / k * (xe[ix + 1] - xe[ix])
                acc += puddle_penalty(x, y, radius, factor)
        out[s] = acc / (k * k)
    return out


FINAL_RULES = ("centre", "inside")


def layer_final_states(x_edges, y_edges, rule: str = "centre",
                       params: PuddleParams = PuddleParams()) -> np.ndarray:
    """Final cells of a tiling, as a boolean mask in flat-index order.

    A shifted tiling has cells that straddle the edge of X_f = (0.9, 1)^2 (the thesis does not
    say what they are). ``centre``: a cell is final when its centre lies in X_f, so a cell
    mostly inside the goal counts as goal; ``inside``: only cells wholly inside X_f, as
    ``tasks.puddle.final_states`` takes them on uniform grids. On a uniform grid with sqrt(N) a
    multiple of 10 (every grid of the thesis) the two agree. ``centre`` is the default: the
    tilings' values come out closer to those of a fine grid (at N_tile = 20^2 the superposed
    function is 1.3 steps off the N = 100^2 values on average, against 2.0 with ``inside``).
    """
    xe, ye = np.asarray(x_edges, dtype=np.float64), np.asarray(y_edges, dtype=np.float64)
    g = params.goal_low
    if rule == "centre":
        fx, fy = 0.5 * (xe[:-1] + xe[1:]) > g, 0.5 * (ye[:-1] + ye[1:]) > g
    elif rule == "inside":
        fx, fy = xe[:-1] >= g - 1e-9, ye[:-1] >= g - 1e-9
    else:
        raise ValueError(f"final rule must be one of {FINAL_RULES}, got {rule!r}")
    return (fy[:, None] & fx[None, :]).ravel()


def build_layer_mdp(x_edges, y_edges, width: float, eta: float = 1e-7, renormalise: bool = True,
                    reward_points_per_axis: int = 10, final_rule: str = "centre",
                    params: PuddleParams = PuddleParams()) -> SparseMDP:
    """The puddle-world MDP on the rectangular cells x_edges x y_edges of [0, 1]^2.

    States are numbered i_y n_x + i_x (Eq. 2.16) with n_x = len(x_edges) - 1. ``width`` is the
    nominal cell width: that of the out-of-world cells and of the wall segment of App. A.2.
    ``eta`` and ``renormalise`` act per axis as in ``tasks.puddle.build_model``; ``final_rule``
    is that of ``layer_final_states``.
    """
    xe = np.ascontiguousarray(x_edges, dtype=np.float64)
    ye = np.ascontiguousarray(y_edges, dtype=np.float64)
    for nm, e in (("x_edges", xe), ("y_edges", ye)):
        if e.ndim != 1 or e.size < 2 or not np.all(np.diff(e) > 0):
            raise ValueError(f"{nm} must be strictly increasing with at least 2 entries")
        if e[0] != 0.0 or e[-1] != 1.0:
            raise ValueError(f"{nm} must run from 0 to 1, got {e[0]} .. {e[-1]}")
    if not width > 0:
        raise ValueError(f"width must be positive, got {width}")
    if not 0 < eta < 0.5:
        raise ValueError(f"eta must lie in (0, 0.5), got {eta}")
    if reward_points_per_axis < 1:
        raise ValueError(f"reward_points_per_axis must be >= 1, got {reward_points_per_axis}")
    controls = params.controls()
    Px, Rx, tcx, kx, fx, sx = axis_table(xe, width, controls[:, 0], params.sigma, eta, renormalise)
    Py, Ry, tcy, ky, fy, sy = axis_table(ye, width, controls[:, 1], params.sigma, eta, renormalise)
    mx, my = xe.size - 1, ye.size - 1
    N, M = mx * my, len(ACTIONS)
    terminal = layer_final_states(xe, ye, final_rule, params)
    args = (xe, ye, float(width), Rx, Ry, Px, Py, fx, sx, fy, sy, tcx, tcy, terminal)
    counts = np.zeros(N * M, dtype=np.int64)
    _layer_pass(*args, False, counts, np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1))
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    succ = np.empty(indptr[-1], dtype=np.int32)
    prob = np.empty(indptr[-1])
    _layer_pass(*args, True, counts, indptr, succ, prob)
    reward = -1.0 - _cell_penalties(xe, ye, int(reward_points_per_axis), params.puddle_radius,
                                    params.puddle_penalty)
    iy, ix = np.divmod(np.arange(N), mx)
    kept = (ky.T[iy] * kx.T[ix])  # (N, M): mass left by the cut-off, per axis
    return SparseMDP(N, M, indptr, succ, prob, np.repeat(reward[:, None], M, axis=1), terminal,
                     0.0, 1.0 - kept)


# ----------------------------------------------------------------------------- tile coding
@dataclass
class TileCoding:
    """Five (or any number of) tilings of the world and the value function of each."""

    n_tile: int
    shifts: tuple
    x_edges: list
    y_edges: list
    values: list
    sweeps: list = field(default_factory=list)
    converged: list = field(default_factory=list)
    seconds: list = field(default_factory=list)
    final_rule: str = "centre"

    @property
    def n_layers(self) -> int:
        return len(self.values)

    @property
    def n_values(self) -> int:
        return int(sum(v.size for v in self.values))

    def size_bits(self, z: int) -> int:
        """z bits per stored value: Eq. 2.22 for the thesis's five tilings."""
        return self.n_values * int(z)

    def value_function(self, z: int | None = None) -> ValueFunction:
        """The superposed function (mean over tilings), values recorded at z bits on one scale
        [min, max] over all tilings."""
        n = self.n_tile
        cells = [[xe.size - 1, ye.size - 1] for xe, ye in zip(self.x_edges, self.y_edges)]
        origin = [[-sx / n, -sy / n] for sx, sy in self.shifts]
        ptr = np.concatenate([[0], np.cumsum([v.size for v in self.values])])
        return make_value_function(np.concatenate(self.values), ptr, origin, cells, [float(n)] * self.n_layers,
                     z, False, "tile")


def tile_coding(n_tile: int, shifts=THESIS_SHIFTS, theta: float = 1e-6,
                max_sweeps: int = 100_000, order: str = "ascending", eta: float = 1e-7,
                renormalise: bool = True, reward_points_per_axis: int = 10,
                final_rule: str = "centre", layer_values: dict | None = None,
                params: PuddleParams = PuddleParams()) -> TileCoding:
    """Value iteration (Fig. 2.5) on every tiling of sqrt(N_tile) = ``n_tile`` cells per axis.

    ``shifts`` are (x, y) offsets in cells of each tiling, each in [0, 1). ``layer_values`` may
    give the converged values of some tilings by index (e.g. {0: V} from the plain n_tile x
    n_tile value iteration, which S_0 is: line 867); those tilings are not solved again.
    """
    n = int(n_tile)
    if n < 1:
        raise ValueError(f"n_tile must be a positive integer, got {n_tile!r}")
    shifts = tuple((float(sx), float(sy)) for sx, sy in shifts)
    if not shifts:
        raise ValueError("need at least one tiling")
    layer_values = dict(layer_values or {})
    out = TileCoding(n, shifts, [], [], [], final_rule=final_rule)
    for k, (sx, sy) in enumerate(shifts):
        xe, ye = layer_edges(n, sx), layer_edges(n, sy)
        out.x_edges.append(xe)
        out.y_edges.append(ye)
        size = (xe.size - 1) * (ye.size - 1)
        if k in layer_values:
            V = np.ascontiguousarray(layer_values.pop(k), dtype=np.float64).ravel()
            if V.size != size:
                raise ValueError(f"layer_values[{k}] must hold {size} values, got {V.size}")
            out.values.append(V)
            out.sweeps.append(0)
            out.converged.append(True)
            out.seconds.append(0.0)
            continue
        t0 = time.perf_counter()
        mdp = build_layer_mdp(xe, ye, 1.0 / n, eta, renormalise, reward_points_per_axis,
                              final_rule, params)
        res = dp.value_iteration(mdp, theta=theta, max_sweeps=max_sweeps, order=order)
        del mdp
        out.values.append(res.V)
        out.sweeps.append(res.sweeps)
        out.converged.append(res.converged)
        out.seconds.append(time.perf_counter() - t0)
    if layer_values:
        raise ValueError(f"layer_values names tilings {sorted(layer_values)} beyond the "
                         f"{len(shifts)} given")
    return out
