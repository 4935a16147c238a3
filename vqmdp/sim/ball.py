"""Continuous simulation of going to the ball (Sec. 6.2.2, 6.2.4, 6.2.6).

The robot moves by the rigid motion of Table 6.2 (the thesis ignores the dispersion of a
step, so the motion is deterministic unless ``motion_noise`` is given); the ball stays where
it is on the field. A trial succeeds when the robot's state is final, and fails when the state
leaves the state space or after ``max_steps`` actions (100 in Sec. 6.2.4).

Sensing (Sec. 6.2.6, conditions I-III): with a ``SensorNoise`` the map is read at an estimate
of the state, drawn as ``vqmdp.sim.sensing`` says. An estimate outside the state space is
clipped into its nearest cell: the robot had actions assigned there that bring it back
(Sec. 6.2.6). In that mode the trial also follows the experiment: the robot pushes
forward once it senses a final state, and succeeds when the true ball lies ahead of it within
its half width plus the ball's radius and the push sends it towards the sky-blue goal (the
true heading has a positive x component, so the ball's x grows); otherwise it fails.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..tasks.ball import DISPLACEMENTS, BallGrid, state_index, terminal_mask
from ..tasks.robocup import FIELD_X, FIELD_Y, ball_field_position, relative_ball, robot_motion
from .sensing import SensorNoise, sensed_pose_and_ball

START_DISTRIBUTIONS = ("cells", "field")
START_READINGS = ("both_200mm", "robot_at_wall")  # condition III's start
# half the ERS-210's width (150 mm, Sec. 6.1.1) plus the ball's radius (about 40 mm)
PUSH_HALF_WIDTH_MM = 115.0


@dataclass
class Trials:
    """Per-trial outcome; ``steps`` counts actions (the push included in sensing mode)."""

    success: np.ndarray
    steps: np.ndarray

    @property
    def success_rate(self) -> float:
        return float(self.success.mean())

    @property
    def mean_steps(self) -> float:
        return float(self.steps[self.success].mean()) if self.success.any() else float("nan")


@numba.njit(cache=True)
def _clip_index(edges, v):
    i = np.searchsorted(edges, v, side="right") - 1
    return min(max(i, 0), edges.size - 2)


@numba.njit(cache=True)
def clipped_index(ex, ey, et, er, ep, x, y, theta, r, phi):
    ix, iy = _clip_index(ex, x), _clip_index(ey, y)
    it = _clip_index(et, (theta + 180.0) % 360.0 - 180.0)
    ir, ip = _clip_index(er, r), _clip_index(ep, phi)
    ny, nt, nr, nph = ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    return (((ix * ny + iy) * nt + it) * nr + ir) * nph + ip


@numba.njit(cache=True)
def _run(policy, terminal, ex, ey, et, er, ep, starts, max_steps, sigmas, sensing, seed,
         record, traj):
    np.random.seed(seed)
    n = starts.shape[0]
    success = np.zeros(n, dtype=np.bool_)
    steps = np.zeros(n, dtype=np.int64)
    for t in range(n):
        x, y, th, bx, by = starts[t, 0], starts[t, 1], starts[t, 2], starts[t, 3], starts[t, 4]
        for step in range(max_steps + 1):
            r, ph = relative_ball(x, y, th, bx, by)
            if record:
                traj[t, step, 0], traj[t, step, 1], traj[t, step, 2] = x, y, th
            s = state_index(ex, ey, et, er, ep, x, y, th, r, ph)
            if s < 0:
                break  # left the state space
            if sensing:
                ex_, ey_, eth, er_, eph = sensed_pose_and_ball(x, y, th, r, ph, sigmas)
                sensed = clipped_index(ex, ey, et, er, ep, ex_, ey_, eth, er_, eph)
            else:
                sensed = s
            if terminal[sensed]:
                if not sensing:
                    success[t] = True
                else:  # march forward: the ball is hit when it lies ahead within the
                    # robot's half width plus its radius, and rolls towards the goal when
                    # the robot heads towards +x
                    steps[t] += 1
                    p = np.radians(ph)
                    ahead = r * np.cos(p) > 0.0 and abs(r * np.sin(p)) < PUSH_HALF_WIDTH_MM
                    success[t] = ahead and np.cos(np.radians(th)) > 0.0
                break
            if step == max_steps:
                break
            a = policy[sensed]
            x, y, th = robot_motion(x, y, th, DISPLACEMENTS[a, 0], DISPLACEMENTS[a, 1],
                                    DISPLACEMENTS[a, 2])
            steps[t] += 1
    return success, steps


def run(policy, grid: BallGrid, starts, max_steps: int = 100, noise: SensorNoise | None = None,
        seed: int = 0, terminal=None, record: bool = False):
    """Trials from ``starts`` (n, 5): robot (x, y, theta) and ball field position (bx, by).

    Returns ``Trials`` (and the (n, max_steps + 1, 3) robot poses, nan after the end, when
    ``record``)."""
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (grid.n_states,):
        raise ValueError(f"policy must have {grid.n_states} entries, got {policy.shape}")
    terminal = terminal_mask(grid) if terminal is None else np.asarray(terminal, dtype=bool)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    if starts.ndim != 2 or starts.shape[1] != 5:
        raise ValueError(f"starts must be (n, 5) rows (x, y, theta, ball_x, ball_y), got "
                         f"{starts.shape}")
    sigmas = np.zeros(4) if noise is None else noise.sigmas()
    traj = np.full((starts.shape[0] if record else 1, max_steps + 1, 3), np.nan)
    success, steps = _run(policy, terminal, *grid.edges(), starts, int(max_steps), sigmas,
                          noise is not None, int(seed), record, traj)
    trials = Trials(success, steps)
    return (trials, traj) if record else trials


def random_starts(grid: BallGrid, n: int, distribution: str = "cells", seed: int = 0,
                  terminal=None) -> np.ndarray:
    """``n`` initial states (x, y, theta, ball_x, ball_y), none final, ball on the field.

    "cells": a non-final cell uniformly, then a point uniform in it (Step 1 of Sec. 6.2.4,
    "choose an initial state at random", read as a random discrete state); "field": robot
    position, heading and ball position uniform on the field, kept when the state is in the
    state space and not final.
    """
    if distribution not in START_DISTRIBUTIONS:
        raise ValueError(f"start distribution must be one of {START_DISTRIBUTIONS}")
    terminal = terminal_mask(grid) if terminal is None else terminal
    rng = np.random.default_rng(seed)
    edges = grid.edges()
    out = np.empty((0, 5))
    candidates = np.flatnonzero(~terminal)
    while out.shape[0] < n:
        m = 4 * (n - out.shape[0]) + 64
        if distribution == "cells":
            cells = rng.choice(candidates, m)
            lo, hi = grid.grid.bounds(cells)
            p = rng.uniform(lo, hi)
            bx, by = _field_positions(p)
            rows = np.column_stack([p[:, :3], bx, by])
        else:
            rows = np.column_stack([rng.uniform(*FIELD_X, m), rng.uniform(*FIELD_Y, m),
                                    rng.uniform(-180.0, 180.0, m), rng.uniform(*FIELD_X, m),
                                    rng.uniform(*FIELD_Y, m)])
        keep = _valid_starts(rows, edges, terminal)
        out = np.concatenate([out, rows[keep]])
    return out[:n]


def _field_positions(p):
    bx, by = np.empty(p.shape[0]), np.empty(p.shape[0])
    for m in range(p.shape[0]):
        bx[m], by[m] = ball_field_position(*p[m])
    return bx, by


def _valid_starts(rows, edges, terminal):
    keep = (rows[:, 3] >= FIELD_X[0]) & (rows[:, 3] < FIELD_X[1])
    keep &= (rows[:, 4] >= FIELD_Y[0]) & (rows[:, 4] < FIELD_Y[1])
    for m in np.flatnonzero(keep):
        x, y, th, bx, by = rows[m]
        r, ph = relative_ball(x, y, th, bx, by)
        s = state_index(*edges, x, y, th, r, ph)
        keep[m] = s >= 0 and not terminal[s]
    return keep


def condition_starts(condition: str, n: int, seed: int = 0,
                     start_reading: str = "both_200mm") -> np.ndarray:
    """Initial states of conditions I-III (Sec. 6.2.6).

    I: robot on x = 0 with theta = 0, ball on x = 1750 in front of the goal (|y| < 300, the
    goal mouth); II: robot on x = 1750 with theta = 180, ball on x = 0; III: "the robot is
    placed next to a wall ... with theta = 180 ... The ball is placed 200 mm from the wall and
    300 mm in front of the robot", read two ways (``start_reading``): "both_200mm", robot and
    ball 200 mm from the wall (y = -1150 or 1150), the ball 300 mm ahead; "robot_at_wall", the
    robot against the wall (its centre half its 150 mm width from it) and the ball 300 mm ahead
    and 200 mm from the wall. Unstated coordinates are uniform: y for I-II (keeping 100 mm from
    the walls), x and the wall for III (the ball kept on the field)."""
    if start_reading not in START_READINGS:
        raise ValueError(f"start_reading must be one of {START_READINGS}")
    rng = np.random.default_rng(seed)
    margin = 100.0
    y_range = (FIELD_Y[0] + margin, FIELD_Y[1] - margin)
    if condition == "I":
        return np.column_stack([np.zeros(n), rng.uniform(*y_range, n), np.zeros(n),
                                np.full(n, 1750.0), rng.uniform(-300.0, 300.0, n)])
    if condition == "II":
        return np.column_stack([np.full(n, 1750.0), rng.uniform(*y_range, n),
                                np.full(n, 180.0), np.zeros(n), rng.uniform(*y_range, n)])
    if condition == "III":
        side = rng.choice([-1.0, 1.0], n)
        ball_y = side * (FIELD_Y[1] - 200.0)
        robot_y = ball_y if start_reading == "both_200mm" else side * (FIELD_Y[1] - 75.0)
        x = rng.uniform(FIELD_X[0] + 300.0 + margin, FIELD_X[1] - margin, n)
        return np.column_stack([x, robot_y, np.full(n, 180.0), x - 300.0, ball_y])
    raise ValueError(f"condition must be I, II or III, got {condition!r}")
