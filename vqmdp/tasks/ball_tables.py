"""Factored transition tables of the going-to-ball task (Eq. 6.9-6.11, Table 6.3).

P_robot(Delta i, Delta j, k' | k, a) does not depend on the cell (i, j) because the field is
cut into equal intervals and walls are ignored (Sec. 6.2.1); P_ball(h', l' | h, l, a) does
not depend on the robot's pose. Each is estimated by Monte Carlo (points uniform in the cell's
state coordinates, as "choose x in X from s" reads), rows under the cut-off are dropped and
the rest renormalised. A ball row with h' = -1 is "out": the ball leaves the state space
(r or phi outside its domain), which Eq. 6.12 makes an action that is not allowed.

The posterior cell is i + Delta i (the thesis writes [x]_{i - Delta i} with the opposite sign
convention for Delta i; the table is the same up to that sign).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import pandas as pd

from .ball import DISPLACEMENTS, BallGrid, _interval, ball_motion, robot_motion

OUT = -1


@dataclass
class FactorTables:
    """CSR tables: robot rows per (a, k) at ``robot_ptr[a * n_theta + k]``, ball rows per
    (a, h, l) at ``ball_ptr[(a * n_r + h) * n_phi + l]``."""

    shape: tuple
    robot_ptr: np.ndarray
    robot_di: np.ndarray
    robot_dj: np.ndarray
    robot_k: np.ndarray
    robot_p: np.ndarray
    ball_ptr: np.ndarray
    ball_h: np.ndarray
    ball_l: np.ndarray
    ball_p: np.ndarray

    @property
    def n_actions(self) -> int:
        return (self.robot_ptr.size - 1) // self.shape[2]

    def robot_frame(self) -> pd.DataFrame:
        """Table 6.3(a): action, k, Delta i, Delta j, k', P_robot."""
        nt = self.shape[2]
        key = np.repeat(np.arange(self.robot_ptr.size - 1), np.diff(self.robot_ptr))
        return pd.DataFrame({"action": key // nt, "theta_index": key % nt,
                             "delta_i": self.robot_di, "delta_j": self.robot_dj,
                             "theta_index_next": self.robot_k, "p_robot": self.robot_p})

    def ball_frame(self) -> pd.DataFrame:
        """Table 6.3(b): action, h, l, h', l' (-1, -1 for "out"), P_ball."""
        nr, nph = self.shape[3], self.shape[4]
        key = np.repeat(np.arange(self.ball_ptr.size - 1), np.diff(self.ball_ptr))
        return pd.DataFrame({"action": key // (nr * nph), "r_index": (key // nph) % nr,
                             "phi_index": key % nph, "r_index_next": self.ball_h,
                             "phi_index_next": self.ball_l, "p_ball": self.ball_p})

    def ball_allowed(self) -> np.ndarray:
        """(M, n_r, n_phi): no "out" row survived the cut."""
        out = np.zeros(self.ball_ptr.size - 1, dtype=bool)
        key = np.repeat(np.arange(self.ball_ptr.size - 1), np.diff(self.ball_ptr))
        out[key[self.ball_h == OUT]] = True
        return ~out.reshape(self.n_actions, self.shape[3], self.shape[4])


def _concat(parts, dtype):
    return np.concatenate(parts).astype(dtype)


def _cut(keys, n_samples, cutoff):
    """Unique outcome keys with their frequencies; those under ``cutoff`` dropped, the rest
    renormalised."""
    values, counts = np.unique(keys, return_counts=True)
    p = counts / n_samples
    keep = p >= cutoff
    return values[keep], p[keep] / p[keep].sum()


@numba.njit(cache=True)
def _robot_outcomes(ex, ey, et, px, py, pt, dx, dy, dth, out):
    """(Delta i, Delta j, k') of each sample point of one theta cell, as one int key."""
    wx, wy = ex[1] - ex[0], ey[1] - ey[0]
    for n in range(px.size):
        x, y, t = robot_motion(px[n], py[n], pt[n], dx, dy, dth)
        di = int(np.floor(x / wx))
        dj = int(np.floor(y / wy))
        k = _interval(et, t)
        out[n] = ((di + 64) * 128 + (dj + 64)) * 1024 + k


@numba.njit(cache=True)
def _ball_outcomes(er, ep, pr, pp, dx, dy, dth, out):
    for n in range(pr.size):
        r, p = ball_motion(pr[n], pp[n], dx, dy, dth)
        h, l = _interval(er, r), _interval(ep, p)
        out[n] = -1 if (h < 0 or l < 0) else h * 1024 + l


def robot_table(grid: BallGrid, samples: int = 100_000, cutoff: float = 0.01, seed: int = 0):
    """P_robot per (action, theta interval): arrays (ptr, di, dj, k', p)."""
    ex, ey, et, _, _ = grid.edges()
    rng = np.random.default_rng(seed)
    M, nt = DISPLACEMENTS.shape[0], grid.shape[2]
    ptr, di, dj, kk, pp = [0], [], [], [], []
    keys = np.empty(samples, dtype=np.int64)
    for a in range(M):
        for k in range(nt):
            # a point uniform in a cell of the field; its offset from the cell corner is all
            # that matters, so the cell at the origin stands for every (i, j)
            px = rng.uniform(0.0, ex[1] - ex[0], samples)
            py = rng.uniform(0.0, ey[1] - ey[0], samples)
            pt = rng.uniform(et[k], et[k + 1], samples)
            _robot_outcomes(ex, ey, et, px, py, pt, *DISPLACEMENTS[a], keys)
            values, p = _cut(keys, samples, cutoff)
            di.append(values // (128 * 1024) - 64)
            dj.append((values // 1024) % 128 - 64)
            kk.append(values % 1024)
            pp.append(p)
            ptr.append(ptr[-1] + values.size)
    return (np.array(ptr, dtype=np.int64), _concat(di, np.int32), _concat(dj, np.int32),
            _concat(kk, np.int32), _concat(pp, np.float64))


def ball_table(grid: BallGrid, samples: int = 10_000, cutoff: float = 0.01, seed: int = 1):
    """P_ball per (action, r interval, phi interval): arrays (ptr, h', l', p); h' = -1 is out."""
    _, _, _, er, ep = grid.edges()
    rng = np.random.default_rng(seed)
    M, nr, nph = DISPLACEMENTS.shape[0], grid.shape[3], grid.shape[4]
    ptr, hh, ll, pp = [0], [], [], []
    keys = np.empty(samples, dtype=np.int64)
    for a in range(M):
        for h in range(nr):
            for l in range(nph):
                pr = rng.uniform(er[h], er[h + 1], samples)
                ph = rng.uniform(ep[l], ep[l + 1], samples)
                _ball_outcomes(er, ep, pr, ph, *DISPLACEMENTS[a], keys)
                values, p = _cut(keys, samples, cutoff)
                out = values < 0
                hh.append(np.where(out, OUT, values // 1024))
                ll.append(np.where(out, OUT, values % 1024))
                pp.append(p)
                ptr.append(ptr[-1] + values.size)
    return (np.array(ptr, dtype=np.int64), _concat(hh, np.int32), _concat(ll, np.int32),
            _concat(pp, np.float64))


def factor_tables(grid: BallGrid, robot_samples: int = 100_000, ball_samples: int = 10_000,
                  cutoff: float = 0.01, seed: int = 0) -> FactorTables:
    robot = robot_table(grid, robot_samples, cutoff, seed)
    ball = ball_table(grid, ball_samples, cutoff, seed + 1)
    return FactorTables(grid.shape, *robot, *ball)
