"""The RoboCup ground shared by the going-to-ball, scoring and goalkeeper tasks (thesis ch. 6,
App. C): the field, goals and walls of Sec. 6.1.2, action tables, the rigid motion of a robot
and of the ball it sees, and the factored Monte Carlo tables (Eq. 6.9-6.11) built from any
action table.

Frames (Sec. 6.1.2, NOTES.md). Sigma_field has its origin at the centre of the field and its
x-axis towards the sky-blue goal. theta is the direction of the robot's forward axis (its
y-axis), counter-clockwise from the field's x-axis; an action's delta_y is forward, delta_x to
the robot's right, delta_theta counter-clockwise (TurnLeft of Table 6.2 has +28 deg). Eq. 6.8
as printed mixes the axes; we read it as the rigid motion it describes:
  (x', y') = (x, y) + delta_x (sin theta, -cos theta) + delta_y (cos theta, sin theta),
  theta' = theta + delta_theta,
and phi is the ball's direction from the forward axis, positive to the left:
  forward' = r cos phi - delta_y,  left' = r sin phi + delta_x,
  r' = |(forward', left')|,  phi' = atan2(left', forward') - delta_theta.
The ball's field position is unchanged by the move (tested).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..grid import Axis, Grid
from ..mdp.factored import LOST, OUT, FactorTables

# Sec. 6.1.2: the carpet inside the walls is 4.2 m by 2.7 m; each goalmouth 600 mm across and
# 300 mm deep, the sky-blue goal at +x, the yellow one at -x.
FIELD_X = (-2100.0, 2100.0)
FIELD_Y = (-1350.0, 1350.0)
GOAL_WIDTH = 600.0
GOAL_DEPTH = 300.0
GOAL = (2100.0, 0.0)          # the sky-blue goal's centre, the point phi_G aims at (Eq. 6.5)
OWN_GOAL = (-2100.0, 0.0)     # the yellow goal's centre
CORNER_LEG = 300.0            # each corner is cut by an isosceles triangle wall of this leg


def inside_walls(x, y):
    """Whether field points lie inside the walls: on the carpet but for the four corner
    triangles, or inside a goal (600 mm across, 300 mm deep). Vectorised."""
    x, y = np.abs(np.asarray(x, dtype=np.float64)), np.abs(np.asarray(y, dtype=np.float64))
    carpet = (x <= FIELD_X[1]) & (y <= FIELD_Y[1])
    corner = (FIELD_X[1] - x) + (FIELD_Y[1] - y) < CORNER_LEG
    goal = (x > FIELD_X[1]) & (x <= FIELD_X[1] + GOAL_DEPTH) & (y <= GOAL_WIDTH / 2)
    return (carpet & ~corner) | goal


@dataclass(frozen=True)
class ActionTable:
    """A task's actions as data, the format of Tables 6.2, 6.11 and C.3: names, displacements
    (delta_x [mm] to the right, delta_y [mm] forward, delta_theta [deg] to the left) in the
    robot's frame, and for kicks (Table 6.11(b)) the ball's (r_after [mm], phi_after [deg])
    seen from the robot, whose pose a kick leaves unchanged (NaN for walks). The row order is
    the action index (it decides ties)."""

    names: tuple
    displacements: np.ndarray  # (M, 3) float64
    kick_targets: np.ndarray   # (M, 2) float64, NaN for walks

    @classmethod
    def from_rows(cls, walks, kicks=()) -> ActionTable:
        """From (name, delta_x, delta_y, delta_theta) walks, then (name, r_after, phi_after)
        kicks."""
        names = tuple(str(r[0]) for r in walks) + tuple(str(r[0]) for r in kicks)
        if len(set(names)) != len(names):
            raise ValueError("action names must be distinct")
        disp = np.zeros((len(names), 3))
        disp[:len(walks)] = np.array([r[1:] for r in walks], dtype=np.float64).reshape(-1, 3)
        targets = np.full((len(names), 2), np.nan)
        targets[len(walks):] = np.array([r[1:] for r in kicks], dtype=np.float64).reshape(-1, 2)
        return cls(names, disp, targets)

    def __post_init__(self):
        for a in (self.displacements, self.kick_targets):
            a.setflags(write=False)

    @property
    def n_actions(self) -> int:
        return len(self.names)

    @property
    def is_kick(self) -> np.ndarray:
        return ~np.isnan(self.kick_targets[:, 0])

    def index(self, name: str) -> int:
        return self.names.index(name)

    def subset(self, names) -> ActionTable:
        """The actions of ``names``, in that order (a robot's own set, Table 6.11)."""
        rows = [self.index(n) for n in names]
        return ActionTable(tuple(names), self.displacements[rows], self.kick_targets[rows])


def pose_ball_grid(x_range, n_x, y_range, n_y, n_theta, r_edges, phi_range, n_phi) -> Grid:
    """The (x, y, theta, r, phi) grid of a robot and the ball it sees: uniform x, y, phi
    intervals, theta around the circle, r on its edges."""
    return Grid((
        Axis("x", np.linspace(*x_range, n_x + 1)),
        Axis("y", np.linspace(*y_range, n_y + 1)),
        Axis("theta", np.linspace(-180.0, 180.0, n_theta + 1), periodic=True),
        Axis("r", np.asarray(r_edges)),
        Axis("phi", np.linspace(*phi_range, n_phi + 1)),
    ))


# ----------------------------------------------------------------------------- motion
@numba.njit(cache=True, inline="always")
def wrap_deg(a):
    """An angle [deg] in [-180, 180)."""
    return (a + 180.0) % 360.0 - 180.0


@numba.njit(cache=True)
def robot_motion(x, y, theta, dx, dy, dtheta):
    """The robot's pose after a move (dx right, dy forward, dtheta left) in its own frame."""
    t = np.radians(theta)
    s, c = np.sin(t), np.cos(t)
    return x + dx * s + dy * c, y - dx * c + dy * s, wrap_deg(theta + dtheta)


@numba.njit(cache=True)
def ball_motion(r, phi, dx, dy, dtheta):
    """The ball's (r, phi) seen from the robot after the same move."""
    p = np.radians(phi)
    forward = r * np.cos(p) - dy
    left = r * np.sin(p) + dx
    return np.hypot(forward, left), wrap_deg(np.degrees(np.arctan2(left, forward)) - dtheta)


OFF_FIELD_TESTS = ("corners", "centre")


def ball_off_field(edges, test: str = "corners") -> np.ndarray:
    """(n_x, n_y, n_theta, n_r, n_phi) bool over a pose-ball grid's cells (``edges``: the five
    axes' interval edges): the ball lies outside the 4,200 x 2,700 mm rectangle at all 32
    corners of the cell ("corners", both boundary values of each axis: the scoring task's
    ball-out test, Sec. 6.4.4, which gives its 118,788,390 exactly), or at the cell's centre
    ("centre")."""
    if test not in OFF_FIELD_TESTS:
        raise ValueError(f"off-field test must be one of {OFF_FIELD_TESTS}, got {test!r}")
    ex, ey, et, er, ep = (np.asarray(e, dtype=np.float64) for e in edges)
    if test == "centre":
        pick = [[0.5 * (e[:-1] + e[1:])] for e in (ex, ey, et, er, ep)]
    else:
        pick = [[e[:-1], e[1:]] for e in (ex, ey, et, er, ep)]
    shape = tuple(e.size - 1 for e in (ex, ey, et, er, ep))
    out = np.ones(shape, dtype=bool)
    for x in pick[0]:
        for y in pick[1]:
            for t in pick[2]:
                for r in pick[3]:
                    for p in pick[4]:
                        a = np.radians(t[:, None] + p[None, :])            # (nt, nph)
                        bx = (x[:, None, None, None, None]
                              + r[None, None, None, :, None] * np.cos(a)[None, None, :, None, :])
                        by = (y[None, :, None, None, None]
                              + r[None, None, None, :, None] * np.sin(a)[None, None, :, None, :])
                        out &= ((bx < FIELD_X[0]) | (bx > FIELD_X[1]) | (by < FIELD_Y[0])
                                | (by > FIELD_Y[1]))
    return out


def teleport_targets(ball_out: np.ndarray, strict: bool = True) -> np.ndarray:
    """(n_x, n_y, n_theta, n_r, n_phi) int8: for a ball-out cell the r interval its virtual
    transition moves to (Sec. 6.4.4: "an inner interval, which contains a part of the field";
    the outermost inner one not ball-out), -1 elsewhere. A ball-out cell without such an
    interval is an error when ``strict``, else it keeps -1 (stays an ordinary state)."""
    nr = ball_out.shape[3]
    target = np.full(ball_out.shape, -1, dtype=np.int8)
    inside_below = np.full(ball_out.shape[:3] + (ball_out.shape[4],), -1, dtype=np.int8)
    for h in range(nr):
        here = ball_out[:, :, :, h, :]
        target[:, :, :, h, :] = np.where(here, inside_below, -1)
        inside_below = np.where(here, inside_below, np.int8(h))
    if strict and np.any(ball_out & (target < 0)):
        raise ValueError("a ball-out cell has no inner interval inside the field")
    return target


@numba.njit(cache=True)
def ball_field_position(x, y, theta, r, phi):
    t = np.radians(theta + phi)
    return x + r * np.cos(t), y + r * np.sin(t)


@numba.njit(cache=True)
def relative_ball(x, y, theta, bx, by):
    """(r, phi) of a ball at field position (bx, by) seen from pose (x, y, theta)."""
    r = np.hypot(bx - x, by - y)
    return r, wrap_deg(np.degrees(np.arctan2(by - y, bx - x)) - theta)


@numba.njit(cache=True)
def interval(edges, v):
    """Index of the interval holding v, -1 outside [edges[0], edges[-1])."""
    if v < edges[0] or v >= edges[-1]:
        return -1
    return np.searchsorted(edges, v, side="right") - 1


@numba.njit(cache=True)
def step_many(states, actions, disp, out):
    """(x, y, theta, r, phi) rows after the actions' moves ``disp[actions[n]]``."""
    for n in range(states.shape[0]):
        x, y, th, r, ph = states[n]
        dx, dy, dth = disp[actions[n], 0], disp[actions[n], 1], disp[actions[n], 2]
        out[n, 0], out[n, 1], out[n, 2] = robot_motion(x, y, th, dx, dy, dth)
        out[n, 3], out[n, 4] = ball_motion(r, ph, dx, dy, dth)


def step(state, action, actions: ActionTable):
    """Vectorised (x, y, theta, r, phi) after ``action`` (an index or array of indices)."""
    state = np.asarray(state, dtype=np.float64)
    action = np.broadcast_to(np.asarray(action, dtype=np.int64), state.shape[:-1])
    out = np.empty_like(state)
    step_many(state.reshape(-1, 5), action.ravel(), actions.displacements, out.reshape(-1, 5))
    return out


# ----------------------------------------------------------------------------- Monte Carlo tables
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
def _pose_outcomes(ex, ey, et, px, py, pt, dx, dy, dth, out):
    """(Delta i, Delta j, k') of each sample point of one theta cell, as one int key."""
    wx, wy = ex[1] - ex[0], ey[1] - ey[0]
    for n in range(px.size):
        x, y, t = robot_motion(px[n], py[n], pt[n], dx, dy, dth)
        di = int(np.floor(x / wx))
        dj = int(np.floor(y / wy))
        k = interval(et, t)
        out[n] = ((di + 64) * 128 + (dj + 64)) * 1024 + k


@numba.njit(cache=True)
def _ball_outcomes(er, ep, pr, pp, dx, dy, dth, lost_beyond_phi, out):
    for n in range(pr.size):
        r, p = ball_motion(pr[n], pp[n], dx, dy, dth)
        h, l = interval(er, r), interval(ep, p)
        if h >= 0 and l >= 0:
            out[n] = h * 1024 + l
        elif lost_beyond_phi and l < 0 and r >= er[0]:
            out[n] = LOST  # out of view, not touching: a ball-invisible state
        else:
            out[n] = OUT


def pose_table(ex, ey, et, displacements, samples: int = 100_000, cutoff: float = 0.01,
               seed: int = 0):
    """P_robot(Delta i, Delta j, k' | k, a) (Eq. 6.9) on uniform x, y intervals with edges
    ``ex``, ``ey`` and theta edges ``et``, one row block per (action, theta interval):
    arrays (ptr, di, dj, k', p). It does not depend on the cell (i, j): the field is cut into
    equal intervals and walls are ignored (Sec. 6.2.1). Points are uniform in the cell's
    state coordinates, as "choose x in X from s" reads; rows under ``cutoff`` are dropped and
    the rest renormalised."""
    rng = np.random.default_rng(seed)
    M, nt = displacements.shape[0], et.size - 1
    ptr, di, dj, kk, pp = [0], [], [], [], []
    keys = np.empty(samples, dtype=np.int64)
    for a in range(M):
        for k in range(nt):
            # a point uniform in a cell of the field; its offset from the cell corner is all
            # that matters, so the cell at the origin stands for every (i, j)
            px = rng.uniform(0.0, ex[1] - ex[0], samples)
            py = rng.uniform(0.0, ey[1] - ey[0], samples)
            pt = rng.uniform(et[k], et[k + 1], samples)
            _pose_outcomes(ex, ey, et, px, py, pt, *displacements[a], keys)
            values, p = _cut(keys, samples, cutoff)
            di.append(values // (128 * 1024) - 64)
            dj.append((values // 1024) % 128 - 64)
            kk.append(values % 1024)
            pp.append(p)
            ptr.append(ptr[-1] + values.size)
    return (np.array(ptr, dtype=np.int64), _concat(di, np.int32), _concat(dj, np.int32),
            _concat(kk, np.int32), _concat(pp, np.float64))


def relative_ball_table(er, ep, displacements, samples: int = 10_000, cutoff: float = 0.01,
                        seed: int = 1, lost_beyond_phi: bool = False):
    """P_ball(h', l' | h, l, a) (Eq. 6.10) on r edges ``er`` and phi edges ``ep``, one row
    block per (action, r interval, phi interval): arrays (ptr, h', l', p); h' = -1 (``OUT``)
    is "out": the ball leaves the state space, which Eq. 6.12 makes an action that is not
    allowed. It does not depend on the robot's pose. ``lost_beyond_phi`` (the goalkeeper,
    App. C): a ball outside the phi range and not nearer than the first r edge is out of view,
    h' = l' = -2 (``LOST``), rather than out."""
    rng = np.random.default_rng(seed)
    M, nr, nph = displacements.shape[0], er.size - 1, ep.size - 1
    ptr, hh, ll, pp = [0], [], [], []
    keys = np.empty(samples, dtype=np.int64)
    for a in range(M):
        for h in range(nr):
            for l in range(nph):
                pr = rng.uniform(er[h], er[h + 1], samples)
                ph = rng.uniform(ep[l], ep[l + 1], samples)
                _ball_outcomes(er, ep, pr, ph, *displacements[a], lost_beyond_phi, keys)
                values, p = _cut(keys, samples, cutoff)
                out = values < 0  # OUT or LOST, the key itself
                hh.append(np.where(out, values, values // 1024))
                ll.append(np.where(out, values, values % 1024))
                pp.append(p)
                ptr.append(ptr[-1] + values.size)
    return (np.array(ptr, dtype=np.int64), _concat(hh, np.int32), _concat(ll, np.int32),
            _concat(pp, np.float64))


def factor_tables(edges, displacements, robot_samples: int = 100_000,
                  ball_samples: int = 10_000, cutoff: float = 0.01,
                  seed: int = 0, lost_beyond_phi: bool = False) -> FactorTables:
    """Both tables of a (x, y, theta, r, phi) grid with axis ``edges`` (five arrays); the ball
    table's seed is ``seed + 1``."""
    ex, ey, et, er, ep = edges
    robot = pose_table(ex, ey, et, displacements, robot_samples, cutoff, seed)
    ball = relative_ball_table(er, ep, displacements, ball_samples, cutoff, seed + 1,
                               lost_beyond_phi)
    shape = tuple(e.size - 1 for e in edges)
    return FactorTables(shape, *robot, *ball)
