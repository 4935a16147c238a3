"""Acting from a state-value function instead of a state-action map (Sec. 2.4.1, 2.4.2).

A value function here is one or more uniform lattices of cell values over the puddle world
(``ValueFunction``): the plain table of Fig. 2.9 (one lattice, read at the cell holding the
point), the five shifted tilings of tile coding (``tilecoding``, read as the mean of the five
cells holding the point) or the plain table interpolated by Eq. 2.23 (``interpolation``).

The agent (``ValueFunctionPolicy``) decides at a continuous state x by Monte Carlo look-ahead:
for each action a it draws l posterior states x'_a^(i) from the task's own noise model
(x' = x + u_a + N(0, sigma^2 I), stopped at the wall as Fig. 2.7 says: ``sim.puddle.wall_step``)
and takes

    Q^(x, a) = (1/l) sum_i [ r^a_{x x'} + V(x'_a^(i)) ]             (Eq. 2.19)
    pi(x)    = argmax_a Q^(x, a)        (lowest action index on ties) (Eq. 2.20)

with r^a_{x x'} = r_x = -1 - 400 max{0.1 - l(x), 0} (Eq. 2.14: the reward depends on the state
left only). That is also the reward the value iteration of this package backs up (Eq. 2.18 charges
a cell its own penalty), so Q^ is consistent with V; r_x is the same for every action and does not
change the choice. A sample that lands in X_f reads the final value 0 (Eq. 2.9 fixes the values of
final states), not whatever the lattice cell holding it stores; for grids whose cells tile X_f
exactly (sqrt(N) a multiple of 10) the two agree.

Stored values are quantised to z bits (Sec. 2.4.2, thesis line 878: "We use 32[bit] for computing
it and reduce the number to z[bit] at recording. Each value is rounded off to a number from 0 to
2^z - 1 evenly"): read here as a uniform quantiser over [min V, max V] of all stored values,
code = floor((V - min) / (max - min) * (2^z - 1) + 1/2), decoded min + code (max - min)/(2^z - 1).
Values are computed in float64 (the thesis: 32 bits) and rounded only at recording. The two end
points are not counted in the size, as the thesis does not (Sec. 2.2.1, line 639: "zN[bit]";
Eq. 2.22): size = (number of stored values) * z.

Sec. 2.4.4 uses N >= 20^2 for these functions. At N = 10^2 a step (0.05) is half a cell, the
look-ahead samples of every action mostly read the agent's own cell, and ties on such plateaus
can hold the agent between two cells until the step cap (about 7 % of runs at l = 100).

Runs in the continuous world (``evaluate_value_policy``) are those of ``sim.puddle.evaluate``
(same start points, same step and wall rule, same two return conventions, same per-start keys
from ``numpy.random.Generator(seed)`` feeding a splitmix64 stream), except that an agent standing
still on a wall is stepped one step at a time: it re-decides with fresh samples every step, so the
map simulator's shortcut of drawing how long it stays is not valid for it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from math import floor

import numba
import numpy as np

from ..sim.puddle import Evaluation, normal_pair, start_points, wall_step
from ..tasks.puddle import ACTIONS, PuddleParams, puddle_penalty

UNQUANTISED_BITS = 64  # a value held as float64 when z is None


# ----------------------------------------------------------------------------- quantisation
@dataclass(frozen=True)
class Quantised:
    """Values recorded at z bits: integer codes 0 .. 2^z - 1 on an even scale [low, high]."""

    codes: np.ndarray
    low: float
    high: float
    z: int

    @property
    def levels(self) -> int:
        return (1 << self.z) - 1

    def decode(self) -> np.ndarray:
        if self.high == self.low:
            return np.full(self.codes.shape, self.low)
        return self.low + self.codes.astype(np.float64) * (self.high - self.low) / self.levels


def quantise(values, z: int, low: float | None = None, high: float | None = None) -> Quantised:
    """Round ``values`` evenly onto 0 .. 2^z - 1 over [low, high] (default: their min and max).

    Sec. 2.4.2: "Each value is rounded off to a number from 0 to 2^z - 1 evenly"; rounding is
    half up (floor(f + 1/2)), values outside [low, high] saturate.
    """
    z = int(z)
    if not 1 <= z <= 32:
        raise ValueError(f"z (bits per value) must be in 1..32, got {z}")
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError("values to quantise must be finite and non-empty")
    low = float(v.min()) if low is None else float(low)
    high = float(v.max()) if high is None else float(high)
    if not high >= low:
        raise ValueError(f"need low <= high, got [{low}, {high}]")
    levels = (1 << z) - 1
    if high == low:
        codes = np.zeros(v.shape, dtype=np.uint64)
    else:
        f = (v - low) / (high - low) * levels
        codes = np.clip(np.floor(f + 0.5), 0, levels).astype(np.uint64)
    return Quantised(codes, low, high, z)


# ----------------------------------------------------------------------------- representation
@dataclass
class ValueFunction:
    """V(x) read from L uniform lattices over the world (x, y in (0, 1)).

    Lattice l has cells of side 1/cells_per_unit[l] whose corner (0, 0) is at origin[l] = (x, y)
    (negative for a shifted tiling; its first cells are cut by the wall), cells[l] = (n_x, n_y),
    and values[layer_ptr[l]:layer_ptr[l+1]] in the thesis's order i = i_y n_x + i_x (Eq. 2.16).
    A point reads, in each lattice, the cell holding it (clamped onto the lattice: the wall
    points x = 1, y = 1 belong to the last cells) and V is the mean over lattices; with
    ``interpolate`` (one lattice only) it is Eq. 2.23 instead. ``values`` are as decoded from
    the z-bit codes when ``z`` is given.
    """

    values: np.ndarray
    layer_ptr: np.ndarray
    origin: np.ndarray
    cells: np.ndarray
    cells_per_unit: np.ndarray
    z: int | None = None
    interpolate: bool = False
    kind: str = "table"
    quantised: Quantised | None = field(default=None, repr=False)
    raw: np.ndarray | None = field(default=None, repr=False)  # the values before rounding

    def __post_init__(self):
        self.values = np.ascontiguousarray(self.values, dtype=np.float64)
        self.layer_ptr = np.ascontiguousarray(self.layer_ptr, dtype=np.int64)
        self.origin = np.ascontiguousarray(self.origin, dtype=np.float64).reshape(-1, 2)
        self.cells = np.ascontiguousarray(self.cells, dtype=np.int64).reshape(-1, 2)
        self.cells_per_unit = np.ascontiguousarray(self.cells_per_unit, dtype=np.float64).ravel()
        L = self.n_layers
        if L < 1 or self.origin.shape[0] != L or self.cells_per_unit.size != L:
            raise ValueError("layer_ptr, origin, cells and cells_per_unit disagree on the layers")
        if np.any(self.cells < 1) or np.any(np.diff(self.layer_ptr) != self.cells.prod(axis=1)):
            raise ValueError("each layer needs n_x * n_y >= 1 values")
        if self.layer_ptr[0] != 0 or self.layer_ptr[-1] != self.values.size:
            raise ValueError(f"layer_ptr must run from 0 to values.size = {self.values.size}")
        if not np.all(np.isfinite(self.values)):
            raise ValueError("values must be finite")
        if self.interpolate and L != 1:
            raise ValueError("Eq. 2.23 interpolation is defined on one lattice")

    @property
    def n_layers(self) -> int:
        return int(self.layer_ptr.size - 1)

    @property
    def n_values(self) -> int:
        return int(self.values.size)

    @property
    def bits_per_value(self) -> int:
        return UNQUANTISED_BITS if self.z is None else int(self.z)

    @property
    def size_bits(self) -> int:
        """z bits per stored value: z N (Sec. 2.2.1), Eq. 2.22 for the five tilings."""
        return self.n_values * self.bits_per_value

    def layer(self, l: int) -> np.ndarray:
        """Values of lattice l as an (n_y, n_x) array."""
        nx, ny = self.cells[l]
        return self.values[self.layer_ptr[l]:self.layer_ptr[l + 1]].reshape(ny, nx)

    def __call__(self, points) -> np.ndarray:
        """V at points (..., 2) given as (x, y); no final-state rule (that is the agent's)."""
        pts = np.asarray(points, dtype=np.float64)
        if pts.shape[-1] != 2:
            raise ValueError(f"points need (x, y) coordinates, got shape {pts.shape}")
        flat = np.ascontiguousarray(pts.reshape(-1, 2))
        out = np.empty(flat.shape[0])
        _read_many(flat, self.values, self.layer_ptr, self.origin, self.cells,
                   self.cells_per_unit, self.interpolate, out)
        return out.reshape(pts.shape[:-1])

    def with_bits(self, z: int | None) -> "ValueFunction":
        """The same function recorded at z bits (None: unquantised), from the unrounded values."""
        raw = self.values if self.raw is None else self.raw
        return make_value_function(raw, self.layer_ptr, self.origin, self.cells, self.cells_per_unit, z,
                     self.interpolate, self.kind)


def make_value_function(values, layer_ptr, origin, cells, cells_per_unit, z, interpolate,
                        kind) -> ValueFunction:
    """A ``ValueFunction`` of stored ``values`` (quantised to z bits unless z is None)."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    q = None if z is None else quantise(values, z)
    return ValueFunction(values if q is None else q.decode(), layer_ptr, origin, cells,
                         cells_per_unit, None if z is None else int(z), interpolate, kind, q,
                         values)


def raster(value: ValueFunction, per_axis: int = 200) -> np.ndarray:
    """V at the centres of a per_axis x per_axis raster, shape (y, x), y rising with the row:
    the images of Fig. 2.9, 2.15 and 2.17."""
    c = (np.arange(int(per_axis)) + 0.5) / int(per_axis)
    xx, yy = np.meshgrid(c, c, indexing="xy")
    return value(np.stack([xx, yy], axis=-1))


def table(V, n: int, z: int | None = None) -> ValueFunction:
    """The plain look-up table of Fig. 2.9: n x n cell values (Eq. 2.16 order) at z bits."""
    n = int(n)
    V = np.asarray(V, dtype=np.float64).ravel()
    if n < 1 or V.size != n * n:
        raise ValueError(f"V must hold n*n = {n * n} values, got {V.size}")
    return make_value_function(V, [0, n * n], [[0.0, 0.0]], [[n, n]], [float(n)], z, False, "table")


# ----------------------------------------------------------------------------- kernels
@numba.njit(cache=True, inline="always")
def _clamp(i, m):
    return 0 if i < 0 else (m - 1 if i >= m else i)


@numba.njit(cache=True, inline="always")
def _read(x, y, values, ptr, origin, cells, cpu, interp):
    """V(x, y): mean over lattices of the cell holding the point, or Eq. 2.23 on lattice 0."""
    if interp:
        nx, ny = cells[0, 0], cells[0, 1]
        # cell-centre coordinates: centre of cell i sits at i; overlaps of the unit square
        # around the point with its four cells are the bilinear weights (Eq. 2.23)
        fx = (x - origin[0, 0]) * cpu[0] - 0.5
        fy = (y - origin[0, 1]) * cpu[0] - 0.5
        i0, j0 = int(floor(fx)), int(floor(fy))
        tx, ty = fx - i0, fy - j0
        # a cell beyond the wall carries no weight and Eq. 2.23 renormalises: the same as
        # reading the wall cell twice
        i1, j1 = _clamp(i0 + 1, nx), _clamp(j0 + 1, ny)
        i0, j0 = _clamp(i0, nx), _clamp(j0, ny)
        return ((1.0 - ty) * ((1.0 - tx) * values[j0 * nx + i0] + tx * values[j0 * nx + i1])
                + ty * ((1.0 - tx) * values[j1 * nx + i0] + tx * values[j1 * nx + i1]))
    L = ptr.size - 1
    acc = 0.0
    for l in range(L):
        nx, ny = cells[l, 0], cells[l, 1]
        ix = _clamp(int(floor((x - origin[l, 0]) * cpu[l])), nx)
        iy = _clamp(int(floor((y - origin[l, 1]) * cpu[l])), ny)
        acc += values[ptr[l] + iy * nx + ix]
    return acc / L


@numba.njit(parallel=True, cache=True)
def _read_many(points, values, ptr, origin, cells, cpu, interp, out):
    for k in numba.prange(points.shape[0]):
        out[k] = _read(points[k, 0], points[k, 1], values, ptr, origin, cells, cpu, interp)


@numba.njit(cache=True, inline="always")
def _sample_value(x, y, ux, uy, ex, ey, sigma, goal, final_value, values, ptr, origin, cells,
                  cpu, interp):
    nx, ny = wall_step(x, y, x + ux + sigma * ex, y + uy + sigma * ey)
    if nx > goal and ny > goal:  # x' in X_f: the run ends there, its value is fixed
        return final_value
    return _read(nx, ny, values, ptr, origin, cells, cpu, interp)


@numba.njit(cache=True)
def _q_hat(state, x, y, ell, common, controls, sigma, goal, radius, factor, final_value,
           values, ptr, origin, cells, cpu, interp, q):
    """Eq. 2.19 for every action into q; returns the advanced random state."""
    M = controls.shape[0]
    for a in range(M):
        q[a] = 0.0
    if common:  # one noise sample shared by all actions (common random numbers)
        for i in range(ell):
            state, ex, ey = normal_pair(state)
            for a in range(M):
                q[a] += _sample_value(x, y, controls[a, 0], controls[a, 1], ex, ey, sigma, goal,
                                      final_value, values, ptr, origin, cells, cpu, interp)
    else:  # l independent samples per action, as Sec. 2.4.1 draws them
        for a in range(M):
            for i in range(ell):
                state, ex, ey = normal_pair(state)
                q[a] += _sample_value(x, y, controls[a, 0], controls[a, 1], ex, ey, sigma, goal,
                                      final_value, values, ptr, origin, cells, cpu, interp)
    r = -1.0 - puddle_penalty(x, y, radius, factor)  # r_x of Eq. 2.14
    for a in range(M):
        q[a] = r + q[a] / ell
    return state


@numba.njit(cache=True, inline="always")
def _argmax(q):
    best = 0
    for a in range(1, q.size):
        if q[a] > q[best]:
            best = a
    return best


@numba.njit(parallel=True, cache=True)
def _q_points(points, keys, ell, common, controls, sigma, goal, radius, factor, final_value,
              values, ptr, origin, cells, cpu, interp, Q):
    for k in numba.prange(points.shape[0]):
        q = np.empty(controls.shape[0])
        _q_hat(keys[k], points[k, 0], points[k, 1], ell, common, controls, sigma, goal, radius,
               factor, final_value, values, ptr, origin, cells, cpu, interp, q)
        Q[k, :] = q


@numba.njit(parallel=True, cache=True)
def _run_value(starts, keys, ell, common, controls, sigma, goal, radius, factor, final_value,
               values, ptr, origin, cells, cpu, interp, max_steps,
               ret_reached, ret_left, steps, capped):
    for k in numba.prange(starts.shape[0]):
        x, y = starts[k, 0], starts[k, 1]
        state = keys[k]
        q = np.empty(controls.shape[0])
        acc_reached, acc_left, t = 0.0, 0.0, 0
        while t < max_steps and not (x > goal and y > goal):
            state = _q_hat(state, x, y, ell, common, controls, sigma, goal, radius, factor,
                           final_value, values, ptr, origin, cells, cpu, interp, q)
            a = _argmax(q)
            state, ex, ey = normal_pair(state)
            acc_left += -1.0 - puddle_penalty(x, y, radius, factor)
            x, y = wall_step(x, y, x + controls[a, 0] + sigma * ex, y + controls[a, 1] + sigma * ey)
            acc_reached += -1.0 - puddle_penalty(x, y, radius, factor)
            t += 1
        ret_reached[k], ret_left[k], steps[k] = acc_reached, acc_left, t
        capped[k] = not (x > goal and y > goal)


# ----------------------------------------------------------------------------- the agent
@dataclass
class ValueFunctionPolicy:
    """pi_Q^ of Eq. 2.20: argmax of the Monte Carlo action values of Eq. 2.19 with l samples."""

    value: ValueFunction
    n_samples: int
    common_noise: bool = False
    params: PuddleParams = field(default_factory=PuddleParams)
    final_value: float = 0.0

    def __post_init__(self):
        if not isinstance(self.value, ValueFunction):
            raise TypeError(f"value must be a ValueFunction, got {type(self.value).__name__}")
        if int(self.n_samples) != self.n_samples or self.n_samples < 1:
            raise ValueError(f"n_samples (l) must be a positive integer, got {self.n_samples!r}")
        self.n_samples = int(self.n_samples)

    @property
    def size_bits(self) -> int:
        return self.value.size_bits

    def _args(self):
        p, v = self.params, self.value
        return (self.n_samples, bool(self.common_noise), p.controls(), p.sigma, p.goal_low,
                p.puddle_radius, p.puddle_penalty, float(self.final_value), v.values,
                v.layer_ptr, v.origin, v.cells, v.cells_per_unit, v.interpolate)

    def q_hat(self, points, seed: int = 0) -> np.ndarray:
        """Q^(x, a) of Eq. 2.19 at each point (K, 2), shape (K, M); one key per point from seed."""
        pts = _check_points(points)
        keys = _keys(seed, pts.shape[0])
        Q = np.empty((pts.shape[0], len(ACTIONS)))
        _q_points(pts, keys, *self._args(), Q)
        return Q

    def actions(self, points, seed: int = 0) -> np.ndarray:
        """Eq. 2.20 at each point: argmax_a Q^, the lowest index on ties."""
        return np.argmax(self.q_hat(points, seed), axis=1).astype(np.int64)

    def evaluate(self, starts=None, seed: int = 0, max_steps: int = 1000) -> Evaluation:
        return evaluate_value_policy(self, starts, seed, max_steps)


def _check_points(points) -> np.ndarray:
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must have shape (K, 2), got {pts.shape}")
    return pts


def _keys(seed, K):
    # as sim.puddle.evaluate: one 64-bit key per start, independent of the thread count
    return np.random.default_rng(seed).integers(0, 2**63, size=K, dtype=np.uint64)


def evaluate_value_policy(policy: ValueFunctionPolicy, starts=None, seed: int = 0,
                          max_steps: int = 1000) -> Evaluation:
    """Run the value-function agent from every start (x, y) in the continuous world (Sec. 2.4.4).

    Returns the ``sim.puddle.Evaluation`` of the maps (J is the mean return, Eq. 2.3), so
    ``summary()`` gives the same columns: -J at the penalty of the state reached (the thesis's
    convention) and left, mean steps, capped runs.
    """
    if not isinstance(policy, ValueFunctionPolicy):
        raise TypeError(f"policy must be a ValueFunctionPolicy, got {type(policy).__name__}")
    starts = start_points() if starts is None else _check_points(starts)
    if int(max_steps) != max_steps or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    K = starts.shape[0]
    ret_reached, ret_left = np.empty(K), np.empty(K)
    steps = np.empty(K, dtype=np.int64)
    capped = np.empty(K, dtype=np.bool_)
    _run_value(starts, _keys(seed, K), *policy._args(), int(max_steps),
               ret_reached, ret_left, steps, capped)
    g = policy.params.goal_low
    in_goal = (starts[:, 0] > g) & (starts[:, 1] > g)
    return Evaluation(ret_reached, ret_left, steps, capped, in_goal)
