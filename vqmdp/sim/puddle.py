"""Continuous puddle world: maps are run as the thesis runs them (Sec. 2.3.4).

The agent starts at a point, looks its action up in the map cell that holds it, moves by
x' = x + u + N(0, sigma^2 I) (Eq. 2.13) and, if x' is outside the world, stops where the
segment x -> x' meets the wall (Fig. 2.7, read literally: an agent on a wall stepping
outward stays put). A run ends when the agent is in X_f, taken as x > 0.9 and y > 0.9 with
the wall included, or at the step cap.

Two conventions for the puddle penalty of a step are reported (see ../shared/NOTES.md):
``return_reached`` charges each step the penalty of the point it reaches, which reproduces
the thesis's -J; ``return_left`` charges the point it leaves (Eq. 2.14 read literally). They
differ by the start point's penalty. The greedy policy of the MDP is the same under both.

Randomness: one 64-bit key per start, drawn from ``numpy.random.Generator(seed)``, feeds a
splitmix64 stream inside the kernel, so results do not depend on the number of threads.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import cos, erfc, exp, log, pi, sin, sqrt

import numba
import numpy as np

from ..tasks.puddle import PuddleParams, puddle_penalty


@numba.njit(cache=True, inline="always")
def _splitmix(state):
    state = state + np.uint64(0x9E3779B97F4A7C15)
    z = state
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return state, z


@numba.njit(cache=True, inline="always")
def normal_pair(state):
    """Two independent N(0, 1) by Box-Muller."""
    state, z1 = _splitmix(state)
    state, z2 = _splitmix(state)
    u1 = ((z1 >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740992.0)  # (0, 1]
    u2 = (z2 >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    r = sqrt(-2.0 * log(u1))
    return state, r * cos(2.0 * pi * u2), r * sin(2.0 * pi * u2)


@numba.njit(cache=True)
def _uniform(state):
    state, z = _splitmix(state)
    return state, ((z >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740992.0)  # (0, 1]


@numba.njit(cache=True)
def _norm_cdf(z):
    return 0.5 * erfc(-z / sqrt(2.0))


@numba.njit(cache=True)
def _norm_ppf(p):
    """Inverse normal cdf: Acklam's approximation refined by one Halley step (~1e-15)."""
    a = (-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
         1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00)
    b = (-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
         6.680131188771972e+01, -1.328068155288572e+01)
    c = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
         -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00)
    d = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
         3.754408661907416e+00)
    if p < 0.02425:
        q = sqrt(-2.0 * log(p))
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / \
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    elif p > 1.0 - 0.02425:
        q = sqrt(-2.0 * log(1.0 - p))
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / \
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    else:
        q = p - 0.5
        r = q * q
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q / \
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    e = _norm_cdf(x) - p
    u = e * sqrt(2.0 * pi) * exp(0.5 * x * x)
    return x - u / (1.0 + 0.5 * x * u)


@numba.njit(cache=True)
def _inward_noise(state, on_low, on_high, shift):
    """Noise of one axis given that the step does not leave through this axis's wall.

    The agent sits on the wall at 0 (``on_low``) or 1 (``on_high``); the step moves it by
    shift + sigma * e; inward means e >= -shift/sigma at 0 and e <= -shift/sigma at 1.
    Off the walls the noise is unconstrained. Returns (state, e, P(inward)).
    """
    state, u = _uniform(state)
    if on_high:
        p = _norm_cdf(-shift)
        return state, _norm_ppf(u * p), p
    if on_low:
        p = _norm_cdf(shift)
        return state, -_norm_ppf(u * p), p
    state, u2 = _uniform(state)
    return state, sqrt(-2.0 * log(u)) * cos(2.0 * pi * u2), 1.0


@numba.njit(cache=True)
def _leave_wall(state, x, y, ux, uy, sigma):
    """The agent stayed put on a wall (its step pointed out of the world, Fig. 2.7).

    Until a step points inward it keeps staying, independently each step; rather than
    simulate those steps one by one, draw how many there are (geometric) and the noise of
    the first inward step (truncated normals). Same distribution as step-by-step simulation.
    Returns (state, further stays, noise x, noise y).
    """
    if sigma <= 0.0:  # no noise: the same step points out again, for ever
        return state, np.int64(1) << 62, 0.0, 0.0
    state, ex, px = _inward_noise(state, x == 0.0, x == 1.0, ux / sigma)
    state, ey, py = _inward_noise(state, y == 0.0, y == 1.0, uy / sigma)
    move = px * py
    state, u = _uniform(state)
    if move <= 0.0:
        return state, np.int64(1) << 62, ex, ey
    stays = log(u) / np.log1p(-move) if move < 1.0 else 0.0
    return state, np.int64(min(stays, 4.0e18)), ex, ey


@numba.njit(cache=True, inline="always")
def wall_step(x, y, nx, ny):
    """Fig. 2.7: end of the segment (x, y) -> (nx, ny) clipped at the first wall it meets."""
    t = 1.0
    if nx > 1.0:
        t = min(t, (1.0 - x) / (nx - x))
    elif nx < 0.0:
        t = min(t, (0.0 - x) / (nx - x))
    if ny > 1.0:
        t = min(t, (1.0 - y) / (ny - y))
    elif ny < 0.0:
        t = min(t, (0.0 - y) / (ny - y))
    if t >= 1.0:
        return nx, ny
    return (min(1.0, max(0.0, x + t * (nx - x))), min(1.0, max(0.0, y + t * (ny - y))))


@numba.njit(cache=True, inline="always")
def _cell(x, y, n):
    ix = min(n - 1, int(x * n))
    iy = min(n - 1, int(y * n))
    return iy * n + ix


@numba.njit(cache=True, inline="always")
def _advance(state, x, y, ux, uy, sigma, stuck, budget):
    """One decision of an agent at (x, y) whose action moves it by (ux, uy).

    If its last step left it where it was (``stuck``), first skip the further steps that
    would too (at most ``budget``). Returns (state, skipped stays, x', y', moved): moved is
    False when the skipped stays used the whole budget.
    """
    stays = 0
    if stuck:
        state, stays, ex, ey = _leave_wall(state, x, y, ux, uy, sigma)
        stays = min(stays, budget)
        if stays >= budget:
            return state, stays, x, y, False
    else:
        state, ex, ey = normal_pair(state)
    nx, ny = wall_step(x, y, x + ux + sigma * ex, y + uy + sigma * ey)
    return state, stays, nx, ny, True


@numba.njit(parallel=True, cache=True)
def _run(policy, n, starts, keys, controls, sigma, goal, radius, factor, max_steps,
         ret_reached, ret_left, steps, capped):
    for k in numba.prange(starts.shape[0]):
        x, y = starts[k, 0], starts[k, 1]
        state = keys[k]
        acc_reached, acc_left, t = 0.0, 0.0, 0
        stuck = False
        # the penalty of (x, y): the point a step reaches is the one the next step leaves
        # (once a step instead of twice: 9 % of a run's CPU)
        here = puddle_penalty(x, y, radius, factor)
        while t < max_steps and not (x > goal and y > goal):
            a = policy[_cell(x, y, n)]
            state, stays, nx, ny, moved = _advance(state, x, y, controls[a, 0], controls[a, 1],
                                                   sigma, stuck, max_steps - t)
            r = -1.0 - here
            acc_left += stays * r
            acc_reached += stays * r
            t += stays
            if not moved:
                break
            acc_left += r
            stuck = nx == x and ny == y
            x, y = nx, ny
            here = puddle_penalty(x, y, radius, factor)
            acc_reached += -1.0 - here
            t += 1
        ret_reached[k], ret_left[k], steps[k] = acc_reached, acc_left, t
        capped[k] = not (x > goal and y > goal)


@dataclass
class Evaluation:
    """Returns of every run and their summary; J is the mean return (Eq. 2.3)."""

    return_reached: np.ndarray
    return_left: np.ndarray
    steps: np.ndarray
    capped: np.ndarray
    starts_in_goal: np.ndarray

    @property
    def n_runs(self) -> int:
        return int(self.steps.size)

    def summary(self) -> dict:
        n = self.n_runs
        return {
            "n_runs": n,
            "minus_J_steps": float(-self.return_reached.mean()),
            "minus_J_stderr": float(self.return_reached.std(ddof=1) / np.sqrt(n)),
            "minus_J_steps_penalty_left": float(-self.return_left.mean()),
            "minus_J_steps_outside_goal": float(-self.return_reached[~self.starts_in_goal].mean()),
            "mean_steps": float(self.steps.mean()),
            "capped_runs": int(self.capped.sum()),
            "starts_in_goal": int(self.starts_in_goal.sum()),
        }


def start_points(per_axis: int = 1000) -> np.ndarray:
    """The thesis's initial points ((n - 0.5)/k, (m - 0.5)/k), n, m = 1..k, as (x, y) rows."""
    c = (np.arange(per_axis) + 0.5) / per_axis
    xx, yy = np.meshgrid(c, c, indexing="xy")
    return np.stack([xx.ravel(), yy.ravel()], axis=1)


def _check_map(policy, n):
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (n * n,):
        raise ValueError(f"policy must have n*n = {n * n} entries, got {policy.shape}")
    bad = np.flatnonzero((policy < 0) | (policy > 3))
    if bad.size:
        raise ValueError(f"policy[{bad[0]}] = {policy[bad[0]]} is not a puddle action 0..3")
    return policy


def _keys(seed: int, n_starts: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 2**63, size=n_starts, dtype=np.uint64)


def _checked_starts(starts, max_steps):
    starts = start_points() if starts is None else np.ascontiguousarray(starts, dtype=np.float64)
    if starts.ndim != 2 or starts.shape[1] != 2:
        raise ValueError(f"starts must have shape (K, 2), got {starts.shape}")
    if max_steps < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps}")
    return starts


def _runs(policy, n, starts, keys, max_steps, params) -> Evaluation:
    """The runs from ``starts``, the k-th fed by ``keys[k]``: each run depends on its own start
    and key only, so any subset of starts runs as it does among all of them."""
    K = starts.shape[0]
    ret_reached, ret_left = np.empty(K), np.empty(K)
    steps = np.empty(K, dtype=np.int64)
    capped = np.empty(K, dtype=np.bool_)
    _run(policy, int(n), starts, keys, params.controls(), params.sigma, params.goal_low,
         params.puddle_radius, params.puddle_penalty, int(max_steps), ret_reached, ret_left, steps, capped)
    in_goal = (starts[:, 0] > params.goal_low) & (starts[:, 1] > params.goal_low)
    return Evaluation(ret_reached, ret_left, steps, capped, in_goal)


def evaluate(policy, n: int, starts=None, seed: int = 0, max_steps: int = 1000,
             params: PuddleParams = PuddleParams()) -> Evaluation:
    """Run the map ``policy`` (n*n action indices) from every start point (x, y)."""
    policy = _check_map(policy, int(n))
    starts = _checked_starts(starts, max_steps)
    return _runs(policy, n, starts, _keys(seed, starts.shape[0]), max_steps, params)


def pilot_indices(per_axis: int, stride: int) -> np.ndarray:
    """Indices into ``start_points(per_axis)`` of a pilot: the points (i, j) with
    i, j = stride // 2 (mod stride), a regular sub-lattice spread over the whole world."""
    axis = np.arange(stride // 2, per_axis, stride)
    return (axis[:, None] * per_axis + axis[None, :]).ravel()


def _pilot_runs(policy, n, starts_per_axis, seed, max_steps, params, stride, max_capped_share):
    """The lattice, its keys, the pilot's indices and the pilot's runs of one map."""
    if stride < 1 or stride > starts_per_axis:
        raise ValueError(f"stride must be in 1..{starts_per_axis}, got {stride}")
    if not 0.0 <= max_capped_share <= 1.0:
        raise ValueError(f"max_capped_share must be in [0, 1], got {max_capped_share}")
    policy = _check_map(policy, int(n))
    starts = _checked_starts(start_points(starts_per_axis), max_steps)
    keys = _keys(seed, starts.shape[0])
    pilot = pilot_indices(starts_per_axis, stride)
    return policy, starts, keys, pilot, _runs(policy, n, starts[pilot], keys[pilot], max_steps,
                                              params)


def _completed(policy, n, starts, keys, pilot, first, max_steps, params) -> Evaluation:
    """The pilot's runs ``first`` joined by the runs of every other start: ``evaluate``'s
    Evaluation from all the starts, bit for bit (each run depends on its start and key only)."""
    if pilot.size == starts.shape[0]:
        return first
    rest = np.ones(starts.shape[0], dtype=bool)
    rest[pilot] = False
    second = _runs(policy, n, starts[rest], keys[rest], max_steps, params)
    fields = {}
    for name in ("return_reached", "return_left", "steps", "capped", "starts_in_goal"):
        a = np.empty(starts.shape[0], dtype=getattr(first, name).dtype)
        a[pilot], a[rest] = getattr(first, name), getattr(second, name)
        fields[name] = a
    return Evaluation(**fields)


def evaluate_screened(policy, n: int, starts_per_axis: int, seed: int = 0,
                      max_steps: int = 1000, params: PuddleParams = PuddleParams(), *,
                      stride: int, max_capped_share: float) -> Evaluation:
    """``evaluate`` from the start_points(starts_per_axis) lattice, except for a broken map.

    The pilot (``pilot_indices``: every ``stride``-th point of each axis) runs first. A map
    that leaves more than ``max_capped_share`` of the pilot's runs at the step cap is broken:
    its agents cycle between cells until the cap, which is what a 10^6-start evaluation of it
    spends its time on, and the capped runs alone put its -J above max_capped_share *
    max_steps (10 steps at 1 %, 1000), besides the finished runs' 20-odd steps: far above every
    target of the thesis's tables (its uncompressed maps' -J, 20.3-21.5). Its Evaluation is
    the pilot's (n_runs says how many). Any other map runs the remaining starts too; each run
    depends only on its own start and key (``_runs``), so its Evaluation is ``evaluate``'s from
    all the starts with the same seed, bit for bit.
    """
    policy, starts, keys, pilot, first = _pilot_runs(policy, n, starts_per_axis, seed, max_steps,
                                                     params, stride, max_capped_share)
    if first.capped.mean() > max_capped_share:
        return first
    return _completed(policy, n, starts, keys, pilot, first, max_steps, params)


def evaluate_better(policies, n: int, starts_per_axis: int, seed: int = 0,
                    max_steps: int = 1000, params: PuddleParams = PuddleParams(), *,
                    stride: int, max_capped_share: float) -> tuple[int, list[Evaluation]]:
    """The better of several maps of one task, and each map's Evaluation, for the price of
    about one ``evaluate_screened``: every map runs the pilot, the one with the lowest pilot
    -J (ties to the first) is the better, and only it runs the remaining starts (unless it is
    broken); the others keep the pilot's Evaluation (n_runs says so). All maps meet the same
    starts and noise (the same keys), so the pilot ranks them by their differences, not by
    luck of the draw. Returns (index of the better, Evaluations in the order given)."""
    if not policies:
        raise ValueError("no maps to compare")
    pilots = [_pilot_runs(p, n, starts_per_axis, seed, max_steps, params, stride,
                          max_capped_share) for p in policies]
    firsts = [first for *_, first in pilots]
    better = min(range(len(firsts)), key=lambda i: (-firsts[i].return_reached.mean(), i))
    evaluations = list(firsts)
    if firsts[better].capped.mean() <= max_capped_share:
        policy, starts, keys, pilot, first = pilots[better]
        evaluations[better] = _completed(policy, n, starts, keys, pilot, first, max_steps, params)
    return better, evaluations


def trajectory(policy, n: int, start, seed: int = 0, max_steps: int = 1000,
               params: PuddleParams = PuddleParams()) -> np.ndarray:
    """Points visited from ``start`` (x, y) until the goal or the cap, shape (T + 1, 2)."""
    policy = _check_map(policy, int(n))
    rng = np.random.default_rng(seed)
    controls = params.controls()
    x, y = map(float, start)
    path = [(x, y)]
    g = params.goal_low
    while len(path) <= max_steps and not (x > g and y > g):
        a = policy[_cell(x, y, int(n))]
        ex, ey = rng.standard_normal(2)
        x, y = wall_step(x, y, x + controls[a, 0] + params.sigma * ex,
                         y + controls[a, 1] + params.sigma * ey)
        path.append((x, y))
    return np.array(path)


@numba.njit(cache=True)
def _visits(policy, n, starts, keys, controls, sigma, goal, max_steps, m, counts):
    for k in range(starts.shape[0]):
        x, y = starts[k, 0], starts[k, 1]
        state = keys[k]
        counts[_cell(x, y, m)] += 1
        t = 0
        stuck = False
        while t < max_steps and not (x > goal and y > goal):
            a = policy[_cell(x, y, n)]
            state, stays, nx, ny, moved = _advance(state, x, y, controls[a, 0], controls[a, 1],
                                                   sigma, stuck, max_steps - t)
            counts[_cell(x, y, m)] += stays
            t += stays
            if not moved:
                break
            stuck = nx == x and ny == y
            x, y = nx, ny
            counts[_cell(x, y, m)] += 1
            t += 1


def visit_counts(policy, n: int, starts=None, seed: int = 0, max_steps: int = 1000,
                 cells_per_axis: int = 100, params: PuddleParams = PuddleParams()) -> np.ndarray:
    """How often the agent is in each of cells_per_axis^2 cells over all runs (Fig. 3.13).

    The runs are those of ``evaluate`` with the same seed: the same noise, the same paths.
    """
    policy = _check_map(policy, int(n))
    starts = start_points() if starts is None else np.ascontiguousarray(starts, dtype=np.float64)
    keys = _keys(seed, starts.shape[0])
    counts = np.zeros(cells_per_axis * cells_per_axis, dtype=np.int64)
    _visits(policy, int(n), starts, keys, params.controls(), params.sigma, params.goal_low,
            int(max_steps), int(cells_per_axis), counts)
    return counts
