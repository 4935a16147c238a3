"""Continuous simulation of the goalkeeper (App. C) with its map.

The robot moves by the rigid motion of going to ball (``tasks.robocup``; deterministic, as
``sim.ball``), the ball stays where it is on the field. Each step the map is read at the
robot's state: the visible state of the ball's (r, phi), or the pose's ball-invisible state
when the ball is out of view (no ball at all: ``nan`` ball coordinates). Unlike the model, a
lost ball can come back into view. A trial ends in a final state (its kind, Table C.1(b)),
on leaving S (``out``) or after ``max_steps`` actions (``timeout``); its cost adds Table
C.1(c)'s penalties and the final state's -value, as the value function counts them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..tasks import goalkeeper as tg
from ..tasks.goalkeeper import state_of_ball
from ..tasks.robocup import ball_field_position, inside_walls, robot_motion

OUTCOMES = ("i", "ii", "iii", "out", "timeout")  # final kinds (i)-(iii), then the failures
OUT, TIMEOUT = 3, 4


@dataclass
class GoalkeeperTrials:
    """Per trial: ``outcome`` (index into ``OUTCOMES``), ``steps`` (actions), ``cost``
    [steps] (penalties and the final value, -return)."""

    outcome: np.ndarray
    steps: np.ndarray
    cost: np.ndarray

    def rates(self) -> dict:
        return {name: float((self.outcome == k).mean()) for k, name in enumerate(OUTCOMES)}

    @property
    def final_rate(self) -> float:
        return float((self.outcome < OUT).mean())

    @property
    def mean_steps(self) -> float:
        done = self.outcome < OUT
        return float(self.steps[done].mean()) if done.any() else float("nan")


_FINAL_COSTS = np.array([0.0] + [-tg.FINAL_VALUES[k] for k in tg.FINAL_KINDS[1:]])


@numba.njit(cache=True)
def _final_cost(kind):
    return _FINAL_COSTS[kind]


@numba.njit(cache=True)
def _run(policy, kinds, own_goal, disp, ex, ey, et, er, ep, starts, max_steps, penalties,
         record, traj):
    n = starts.shape[0]
    n_visible = (ex.size - 1) * (ey.size - 1) * (et.size - 1) * (er.size - 1) * (ep.size - 1)
    step_p, lost_p, own_p, out_p = penalties[0], penalties[1], penalties[2], penalties[3]
    outcome = np.full(n, TIMEOUT, dtype=np.int8)
    steps = np.zeros(n, dtype=np.int64)
    cost = np.zeros(n)
    for t in range(n):
        x, y, th, bx, by = starts[t, 0], starts[t, 1], starts[t, 2], starts[t, 3], starts[t, 4]
        s = state_of_ball(ex, ey, et, er, ep, x, y, th, bx, by)
        for step in range(max_steps + 1):
            if record:
                traj[t, step, 0], traj[t, step, 1], traj[t, step, 2] = x, y, th
            if s < 0:
                outcome[t] = OUT
                break
            if kinds[s] > 0:
                outcome[t] = kinds[s] - 1
                cost[t] += _final_cost(kinds[s])
                break
            if step == max_steps:
                break
            a = policy[s]
            x, y, th = robot_motion(x, y, th, disp[a, 0], disp[a, 1], disp[a, 2])
            s2 = state_of_ball(ex, ey, et, er, ep, x, y, th, bx, by)
            cost[t] += step_p
            if s2 < 0:
                cost[t] += out_p
            elif s2 >= n_visible:
                if s < n_visible:
                    cost[t] += lost_p
                if own_goal[s2 - n_visible]:
                    cost[t] += own_p
            steps[t] += 1
            s = s2
    return outcome, steps, cost


def run(policy, grid: tg.GoalkeeperGrid, starts, max_steps: int = 200, kinds=None,
        record: bool = False):
    """Trials from ``starts`` (n, 5): robot (x, y, theta) and the ball's field position
    (nan, nan: no ball). Returns ``GoalkeeperTrials`` (and the (n, max_steps + 1, 3) poses,
    nan after the end, when ``record``)."""
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (grid.n_states,):
        raise ValueError(f"policy must have {grid.n_states} entries, got {policy.shape}")
    kinds = tg.final_kinds(grid) if kinds is None else np.asarray(kinds, dtype=np.int8)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    if starts.ndim != 2 or starts.shape[1] != 5:
        raise ValueError(f"starts must be (n, 5) rows (x, y, theta, ball_x, ball_y), got "
                         f"{starts.shape}")
    penalties = np.array([tg.STEP_PENALTY, tg.LOST_PENALTY, tg.OWN_GOAL_PENALTY,
                          tg.OUT_PENALTY])
    traj = np.full((starts.shape[0] if record else 1, max_steps + 1, 3), np.nan)
    outcome, steps, cost = _run(policy, kinds, tg.own_goal_cells(grid),
                                grid.actions.displacements, *grid.edges(), starts,
                                int(max_steps), penalties, record, traj)
    trials = GoalkeeperTrials(outcome, steps, cost)
    return (trials, traj) if record else trials


START_SETS = ("states", "invisible")


def random_starts(grid: tg.GoalkeeperGrid, n: int, start_set: str = "states", seed: int = 0,
                  kinds=None) -> np.ndarray:
    """``n`` starts (x, y, theta, ball_x, ball_y) in non-final states: "states" draws a state
    uniformly among all non-final ones (visible and invisible), "invisible" among the
    ball-invisible ones; then a point uniform in its cell. A visible state's ball is put
    where (r, phi) says and kept inside the walls (a draw outside is redrawn); an invisible
    state has no ball (nan)."""
    if start_set not in START_SETS:
        raise ValueError(f"start set must be one of {START_SETS}, got {start_set!r}")
    kinds = tg.final_kinds(grid) if kinds is None else kinds
    rng = np.random.default_rng(seed)
    candidates = np.flatnonzero(kinds == 0)
    if start_set == "invisible":
        candidates = candidates[candidates >= grid.n_visible]
    out = np.empty((0, 5))
    nv, pose_grid = grid.n_visible, grid.grid
    while out.shape[0] < n:
        cells = rng.choice(candidates, 2 * (n - out.shape[0]) + 16)
        visible = cells < nv
        # an invisible state's pose cell: the visible state (i, j, k, 0, 0) has its bounds
        pose_cells = np.where(visible, cells, (cells - nv) * grid.shape[3] * grid.shape[4])
        lo, hi = pose_grid.bounds(pose_cells)
        p = rng.uniform(lo, hi)
        rows = np.full((cells.size, 5), np.nan)
        rows[:, :3] = p[:, :3]
        for m in np.flatnonzero(visible):
            rows[m, 3], rows[m, 4] = ball_field_position(*p[m])
        keep = ~visible | inside_walls(np.nan_to_num(rows[:, 3]), np.nan_to_num(rows[:, 4]))
        out = np.concatenate([out, rows[keep]])
    return out[:n]
