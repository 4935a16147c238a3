"""The Acrobot in continuous time under a stored map (thesis Sec. 5.3.3-5.3.4).

The dynamics are integrated by RK4 at 0.02 s; every 0.2 s the torque is read from the map at
the cell holding the state (the mirror cell's torque negated when theta1 >= 180 deg). A trial
succeeds at the first integration step with y2 >= h (T of Eq. 5.4, checked every 0.02 s) and
fails when an angular velocity leaves its domain (S_failure); a trial still running at
``max_time`` is counted as unfinished. Starts are (3i deg, 3j deg, 0, 0), i, j = 0 .. 119,
without those in final cells or already at y2 >= h: 14,167 for the normal map.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import pi

import numba
import numpy as np

from ..tasks.acrobot import DECISION_INTERVAL, HEIGHT, SIM_STEP, TORQUES, AcrobotParams, height, rk4
from ..tasks.acrobot_grid import AcrobotGrid, cell_index, cell_of, success_cells

SUCCESS, FAILED, UNFINISHED = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _height(th1, th2, p):
    return -p[0] * np.cos(th1) - p[1] * np.cos(th1 + th2)


@numba.njit(parallel=True, cache=True)
def _run(starts, policy, n1, n2, k1, k2, v1, v2, torques, p, h, sim_step, per_decision,
         max_decisions, minimum_rule, times, status):
    for r in numba.prange(starts.shape[0]):
        x1, x2, x3, x4 = starts[r, 0], starts[r, 1], starts[r, 2], starts[r, 3]
        status[r] = UNFINISHED
        times[r] = max_decisions * per_decision * sim_step
        done = False
        for d in range(max_decisions):
            idx, mirrored = cell_index(x1, x2, x3, x4, n1, n2, k1, k2, v1, v2)
            if idx < 0:
                status[r] = FAILED
                times[r] = d * per_decision * sim_step
                break
            if minimum_rule:                      # Eq. 5.8 on the state itself
                a = 0 if x3 > 0 else torques.size - 1
            else:
                a = policy[idx]
                if mirrored:
                    a = torques.size - 1 - a
            for k in range(per_decision):
                x1, x2, x3, x4 = rk4(x1, x2, x3, x4, torques[a], sim_step, 1, p)
                t = (d * per_decision + k + 1) * sim_step
                if _height(x1, x2, p) >= h:
                    status[r] = SUCCESS
                    times[r] = t
                    done = True
                    break
                if abs(x3) > v1 or abs(x4) > v2:
                    status[r] = FAILED
                    times[r] = t
                    done = True
                    break
            if done:
                break


def start_states(grid: AcrobotGrid, per_axis: int = 120, step_deg: float = 3.0,
                 h: float = HEIGHT, params: AcrobotParams | None = None) -> np.ndarray:
    """(3i deg, 3j deg, 0, 0) without starts in final cells or already at y2 >= h (Sec. 5.3.4)."""
    params = params or AcrobotParams()
    a = np.deg2rad(step_deg * np.arange(per_axis))
    t1, t2 = np.meshgrid(a, a, indexing="ij")
    x = np.stack([t1.ravel(), t2.ravel(), np.zeros(t1.size), np.zeros(t1.size)], axis=1)
    final = success_cells(grid, h, params)
    w1, w2 = 2 * pi / grid.n_theta1, 2 * pi / grid.n_theta2
    i1 = np.minimum((x[:, 0] // w1).astype(int), grid.n_theta1 - 1)
    i2 = np.minimum((x[:, 1] // w2).astype(int), grid.n_theta2 - 1)
    keep = ~final[i1, i2] & (height(x[:, 0], x[:, 1], params) < h)
    return x[keep]


@dataclass
class AcrobotEvaluation:
    times_s: np.ndarray
    status: np.ndarray

    def summary(self) -> dict:
        ok = self.status == SUCCESS
        return {"trials": int(self.status.size), "successes": int(ok.sum()),
                "failures": int((self.status == FAILED).sum()),
                "unfinished": int((self.status == UNFINISHED).sum()),
                "avg_time_s": float(self.times_s[ok].mean()) if ok.any() else float("nan"),
                "worst_time_s": float(self.times_s[ok].max()) if ok.any() else float("nan"),
                "all_succeeded": bool(ok.all())}


def evaluate(grid: AcrobotGrid, policy, starts=None, max_time: float = 200.0,
             params: AcrobotParams | None = None, h: float = HEIGHT,
             sim_step: float = SIM_STEP, decision_interval: float = DECISION_INTERVAL
             ) -> AcrobotEvaluation:
    """Run the stored ``policy`` (action index per stored cell) from every start;
    ``policy="minimum"`` is the 2-bit rule of Eq. 5.8 (tau = -1 if theta1_dot > 0, else +1)."""
    params = params or AcrobotParams()
    minimum_rule = isinstance(policy, str) and policy == "minimum"
    policy = np.zeros(grid.n_states, np.int8) if minimum_rule else \
        np.ascontiguousarray(policy, dtype=np.int8)
    if policy.shape != (grid.n_states,):
        raise ValueError(f"policy must have {grid.n_states} entries, got {policy.shape}")
    starts = start_states(grid, h=h, params=params) if starts is None else \
        np.ascontiguousarray(starts, dtype=np.float64).reshape(-1, 4)
    per_decision = int(round(decision_interval / sim_step))
    if abs(per_decision * sim_step - decision_interval) > 1e-12:
        raise ValueError("decision_interval must be a whole number of sim_step")
    times = np.empty(len(starts))
    status = np.empty(len(starts), dtype=np.int8)
    v1, v2 = grid.velocity_limits
    _run(starts, policy, grid.n_theta1, grid.n_theta2, grid.n_dtheta1, grid.n_dtheta2,
         float(v1), float(v2), np.asarray(TORQUES, np.float64), params.as_array(), float(h),
         float(sim_step), per_decision, int(np.ceil(max_time / decision_interval)), minimum_rule,
         times, status)
    return AcrobotEvaluation(times, status)


def trajectory(grid: AcrobotGrid, policy, start, max_time: float = 60.0,
               params: AcrobotParams | None = None, h: float = HEIGHT,
               sim_step: float = SIM_STEP, decision_interval: float = DECISION_INTERVAL) -> dict:
    """Time, state, torque and y2 at every integration step of one trial (Fig. 5.4, 5.5, 5.14)."""
    params = params or AcrobotParams()
    p = params.as_array()
    x = np.asarray(start, dtype=np.float64).copy()
    per_decision = int(round(decision_interval / sim_step))
    ts, xs, taus = [0.0], [x.copy()], []
    t, tau = 0.0, 0.0
    for d in range(int(np.ceil(max_time / decision_interval))):
        idx, mir = cell_of(grid, x)
        if idx[0] < 0:
            break
        a = int(policy[idx[0]])
        tau = TORQUES[len(TORQUES) - 1 - a] if mir[0] else TORQUES[a]
        end = False
        for _ in range(per_decision):
            x = np.array(rk4(x[0], x[1], x[2], x[3], tau, sim_step, 1, p))
            t += sim_step
            ts.append(t)
            xs.append(x.copy())
            taus.append(tau)
            if height(x[0], x[1], params) >= h:
                end = True
                break
        if end:
            break
    xs = np.array(xs)
    return {"t_s": np.array(ts), "state": xs, "torque": np.array([taus[0] if taus else 0.0] + taus),
            "y2": height(xs[:, 0], xs[:, 1], params)}


MOTION_KINDS = ("pendular movement", "link 2 passes over link 1", "baton twirling",
                "link 1 swings over the top", "stretching to the goal")


def _odd_pi_crossings(angle) -> int:
    """How often an unwrapped angle passes an odd multiple of pi (upright link 1 / folded
    link 2)."""
    return int(np.count_nonzero(np.diff(np.floor((angle + np.pi) / (2 * np.pi)))))


def motion_segments(trial: dict, min_time: float = 0.6, finish_time: float = 1.2) -> list:
    """Split a ``trajectory`` into half cycles of link 1 (between sign changes of dtheta1, at
    least ``min_time`` long) and name each by the kinds of Fig. 5.6, our reading of Sec.
    5.3.3's narrative: the last ``finish_time`` before the tip reaches h is "stretching to the
    goal" (21.6-22.8 s in Fig. 5.4); a half cycle in which theta1 crosses an odd multiple of pi
    is link 1 "over the top"; else link 2 folding over link 1 twice or more is "baton
    twirling", once "link 2 passes over link 1"; else "pendular movement". Returns (kind,
    first index, last index) in time order."""
    x, t = trial["state"], trial["t_s"]
    reached = trial["y2"][-1] >= HEIGHT
    end = int(np.searchsorted(t, t[-1] - finish_time)) if reached else len(t) - 1
    turns = np.flatnonzero(np.diff(np.sign(x[:end + 1, 2])) != 0) + 1
    bounds = np.concatenate(([0], turns, [end]))
    segments = []
    for i, j in zip(bounds[:-1], bounds[1:]):
        if t[j] - t[i] < min_time:
            continue
        if _odd_pi_crossings(x[i:j + 1, 0]):
            kind = MOTION_KINDS[3]
        elif _odd_pi_crossings(x[i:j + 1, 1]) >= 2:
            kind = MOTION_KINDS[2]
        elif _odd_pi_crossings(x[i:j + 1, 1]) == 1:
            kind = MOTION_KINDS[1]
        else:
            kind = MOTION_KINDS[0]
        segments.append((kind, int(i), int(j)))
    if reached:
        segments.append((MOTION_KINDS[4], end, len(t) - 1))
    return segments
