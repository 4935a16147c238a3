"""RoboCup going to ball (thesis Sec. 6.2): state space, actions, rigid motion, final states.

State (x, y, theta, r, phi) of Table 6.1: the robot's position [mm] and heading [deg] on the
field, and the ball's distance [mm] and direction [deg] seen from the robot. Index Eq. 6.1:
i = 36450 i_x + 2430 i_y + 135 i_theta + 15 i_r + i_phi (axes slowest first).

Field, frames, rigid motion and the Monte Carlo tables are the RoboCup ground's
(``vqmdp.tasks.robocup``); this module holds what is the going-to-ball task's own.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..grid import Grid
from ..mdp.factored import FactorTables
from . import robocup
from .robocup import (FIELD_X, FIELD_Y, GOAL, ActionTable, interval, pose_ball_grid,
                      pose_table, relative_ball_table, wrap_deg)

# Table 6.2: (delta_x [mm] to the right, delta_y [mm] forward, delta_theta [deg] to the left)
ACTIONS = (
    ("Forward", 0.0, 113.0, 0.0), ("TurnRight", 20.0, 5.0, -32.5),
    ("TurnLeft", -15.0, 5.0, 28.0), ("RightForward", 77.0, 75.0, 0.0),
    ("LeftForward", -79.0, 72.5, 0.0), ("RightSide", 114.0, 0.0, 5.0),
    ("LeftSide", -107.0, 0.0, -5.0), ("RollRight", 30.0, 35.0, 17.0),
    ("RollLeft", -30.0, 35.0, -30.0), ("ShortForward", 0.0, 66.0, 0.0),
    ("ShortRightForward", 58.0, 55.0, 0.0), ("ShortLeftForward", -65.0, 56.0, 0.0),
    ("ShortRightSide", 80.0, 0.0, 0.0), ("ShortLeftSide", -66.0, 0.0, 0.0),
    ("ShortRollRight", 25.0, 30.0, 18.0), ("ShortRollLeft", -25.0, 30.0, -30.0),
    ("RightBackward", 84.0, -83.0, -2.8), ("LeftBackward", -73.0, -69.0, 2.0),
    ("RightForward15", 16.0, 84.0, 2.0), ("LeftForward15", -14.0, 102.0, -2.6),
    ("RightForward30", 36.0, 74.0, 0.0), ("LeftForward30", -32.0, 102.0, -4.4),
    ("RightForward60", 102.0, 48.0, 0.0), ("LeftForward60", -102.0, 46.0, 0.0),
    ("RightForward75", 116.0, 34.0, 0.0), ("LeftForward75", -121.0, 26.0, 0.0),
    ("RightBackward15", 36.0, -94.0, 0.0), ("LeftBackward15", -35.0, -95.0, 0.0),
    ("RightBackward30", 56.0, -86.0, 0.0), ("LeftBackward30", -55.0, -84.0, 0.0),
    ("RightBackward60", 110.0, -40.0, 0.0), ("LeftBackward60", -106.0, -42.0, -4.0),
    ("RightBackward75", 115.0, -26.0, 0.0), ("LeftBackward75", -95.0, -23.0, -5.0),
    ("RightForwardTurnLeft", 30.0, 50.0, 17.0), ("LeftForwardTurnRight", -25.0, 70.0, -15.0),
    ("RightForwardTurnRight", 92.0, 80.0, -15.0), ("LeftForwardTurnLeft", -100.0, 80.0, 15.0),
)
ACTION_TABLE = ActionTable.from_rows(ACTIONS)
ACTION_NAMES = ACTION_TABLE.names
DISPLACEMENTS = ACTION_TABLE.displacements  # (38, 3)
FORWARD = 0  # a_0, the push of Sec. 6.2.6
STEP_COST = 1.0  # Eq. 6.12: -1 step per action

# Final states (Eq. 6.4-6.7) as ranges of the state variables; a cell belongs when it lies
# inside the range, which on the thesis's grid gives exactly the printed index sets.
BALL_PHI_RANGE = (-35.0, 35.0)         # [phi]_4 .. [phi]_10, with [r]_0
FACING_THETA_RANGE = (-40.0, 40.0)     # [theta]_7 .. [theta]_10
GOAL_BEARING_LIMIT = 40.0              # -40 <= phi_G < 40 for every point of the cell
WALL_THETA_RANGES = (("y", 0, (-60.0, 20.0)),    # [y]_0, [theta]_6 .. [theta]_9
                     ("y", -1, (-20.0, 60.0)),   # [y]_14, [theta]_8 .. [theta]_11
                     ("x", 0, (-120.0, 120.0)))  # [x]_0, [theta]_3 .. [theta]_14
FINAL_RULES = ("union", "intersection")


def thesis_r_edges() -> np.ndarray:
    """Table 6.1(b): three 100 mm intervals from 150 mm, then widths 200, 300, ..., 700 mm."""
    widths = [100.0] * 3 + [100.0 * w for w in range(2, 8)]
    return 150.0 + np.concatenate([[0.0], np.cumsum(widths)])


@dataclass(frozen=True)
class BallGrid:
    """Discretisation of the going-to-ball state space; counts of uniform intervals per axis.

    ``final_rule`` reads S_robot_f1 of Eq. 6.5: "union" as printed (theta in [-40, 40) deg, or
    the goal within +-40 deg of the heading over the whole cell: 11,060 final states);
    "intersection" asks theta in [-40, 40) and the goal's field bearing within +-40 deg over
    the cell (8,274). The thesis has 8,175, which neither reading gives (NOTES.md).
    """

    n_x: int = 21
    n_y: int = 15
    n_theta: int = 18
    r_edges: tuple = tuple(thesis_r_edges())
    n_phi: int = 15
    phi_range: tuple = (-75.0, 75.0)
    final_rule: str = "union"

    def __post_init__(self):
        if self.final_rule not in FINAL_RULES:
            raise ValueError(f"final_rule must be one of {FINAL_RULES}, got {self.final_rule!r}")
        for name in ("n_x", "n_y", "n_theta", "n_phi"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1")
        object.__setattr__(self, "r_edges", tuple(float(e) for e in self.r_edges))

    @property
    def grid(self) -> Grid:
        return pose_ball_grid(FIELD_X, self.n_x, FIELD_Y, self.n_y, self.n_theta, self.r_edges,
                              self.phi_range, self.n_phi)

    @property
    def shape(self) -> tuple[int, int, int, int, int]:
        return (self.n_x, self.n_y, self.n_theta, len(self.r_edges) - 1, self.n_phi)

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    def edges(self) -> tuple[np.ndarray, ...]:
        """Interval edges of the five axes, for the numba kernels."""
        return tuple(np.ascontiguousarray(a.edges) for a in self.grid.axes)

    def to_dict(self) -> dict:
        return {"n_x": self.n_x, "n_y": self.n_y, "n_theta": self.n_theta,
                "r_edges": list(self.r_edges), "n_phi": self.n_phi,
                "phi_range": list(self.phi_range), "final_rule": self.final_rule}

    @classmethod
    def from_dict(cls, d: dict) -> BallGrid:
        d = dict(d)
        for key in ("r_edges", "phi_range"):
            if key in d:
                d[key] = tuple(d[key])
        return cls(**d)


GRIDS = {
    "thesis": BallGrid(),
    # a coarse grid with the same field, final-state ranges and actions, for tests and CI
    "coarse": BallGrid(n_x=7, n_y=5, n_theta=12, r_edges=(150.0, 450.0, 1350.0, 3150.0),
                       n_phi=5),
}


def _inside(lo, hi, low, high):
    return (lo >= low - 1e-9) & (hi <= high + 1e-9)


def _goal_bearings(x_lo, x_hi, y_lo, y_hi):
    """Smallest and largest field bearing [deg] of the goal over an (x, y) box (at corners)."""
    corners = [(x, y) for x in (x_lo, x_hi) for y in (y_lo, y_hi)]
    b = np.stack([np.degrees(np.arctan2(GOAL[1] - y, GOAL[0] - x)) for x, y in corners])
    return b.min(axis=0), b.max(axis=0)


def terminal_mask(grid: BallGrid) -> np.ndarray:
    """S_f = S_ball_f and (S_robot_f1 or S_robot_f2), Eq. 6.7, on the flat state index."""
    ex, ey, et, er, ep = grid.edges()
    nx, ny, nt, nr, nph = grid.shape
    ix, iy, it = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nt), indexing="ij")
    th_lo, th_hi = et[it], et[it + 1]
    facing = _inside(th_lo, th_hi, *FACING_THETA_RANGE)
    b_lo, b_hi = _goal_bearings(ex[ix], ex[ix + 1], ey[iy], ey[iy + 1])
    # phi_G = bearing - theta over the cell; bearings lie in [-90, 90] and theta in
    # [-180, 180), so |phi_G| < 40 needs no wrap-around
    goal_ahead = (b_hi - th_lo < GOAL_BEARING_LIMIT) & (b_lo - th_hi >= -GOAL_BEARING_LIMIT)
    if grid.final_rule == "union":
        robot_f1 = facing | goal_ahead
    else:  # facing, and the goal's field bearing within +-40 deg from the whole cell
        robot_f1 = facing & (b_hi < GOAL_BEARING_LIMIT) & (b_lo >= -GOAL_BEARING_LIMIT)
    robot_f2 = np.zeros_like(robot_f1)
    for axis, at, theta_range in WALL_THETA_RANGES:
        index = ix if axis == "x" else iy
        count = nx if axis == "x" else ny
        robot_f2 |= (index == at % count) & _inside(th_lo, th_hi, *theta_range)
    robot_final = robot_f1 | robot_f2  # (nx, ny, nt)
    ball_final = np.zeros((nr, nph), dtype=bool)
    ball_final[0] = _inside(ep[:-1], ep[1:], *BALL_PHI_RANGE)
    return (robot_final[:, :, :, None, None] & ball_final[None, None, None]).ravel()


# ----------------------------------------------------------------------------- index, motion, tables
@numba.njit(cache=True)
def state_index(ex, ey, et, er, ep, x, y, theta, r, phi):
    """Eq. 6.2; -1 when the state is outside the state space."""
    ix, iy, ir, ip = interval(ex, x), interval(ey, y), interval(er, r), interval(ep, phi)
    it = interval(et, wrap_deg(theta))
    if ix < 0 or iy < 0 or ir < 0 or ip < 0 or it < 0:
        return -1
    ny, nt, nr, nph = ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    return (((ix * ny + iy) * nt + it) * nr + ir) * nph + ip


def step(state, action):
    """Vectorised (x, y, theta, r, phi) after ``action`` (an index or array of indices)."""
    return robocup.step(state, action, ACTION_TABLE)


def robot_table(grid: BallGrid, samples: int = 100_000, cutoff: float = 0.01, seed: int = 0):
    """Table 6.3(a), P_robot per (action, theta interval): arrays (ptr, di, dj, k', p)."""
    ex, ey, et, _, _ = grid.edges()
    return pose_table(ex, ey, et, DISPLACEMENTS, samples, cutoff, seed)


def ball_table(grid: BallGrid, samples: int = 10_000, cutoff: float = 0.01, seed: int = 1):
    """Table 6.3(b), P_ball per (action, r interval, phi interval): arrays (ptr, h', l', p);
    h' = -1 is out."""
    _, _, _, er, ep = grid.edges()
    return relative_ball_table(er, ep, DISPLACEMENTS, samples, cutoff, seed)


def factor_tables(grid: BallGrid, robot_samples: int = 100_000, ball_samples: int = 10_000,
                  cutoff: float = 0.01, seed: int = 0) -> FactorTables:
    """Both tables (Table 6.3), the ball table's seed ``seed + 1``."""
    return robocup.factor_tables(grid.edges(), DISPLACEMENTS, robot_samples, ball_samples,
                                 cutoff, seed)


# ----------------------------------------------------------------------------- ball off the field
OFF_FIELD_STATES = ("leave", "forbid", "teleport")


@dataclass(frozen=True)
class OffField:
    """How value iteration treats the states whose ball lies off the field (Sec. 6.2 is silent).

    The state space is Table 6.1's direct product, so 171,702 of its 765,450 cells have the
    ball off the 4,200 x 2,700 mm field at all 32 corners ("corners"; 285,316 by the centre,
    "centre"). A robot on the field cannot reach such a ball, and Eq. 6.11's product of P_robot
    (blind to the ball) and P_ball (blind to the pose) lets chains of them run long: their
    costs settle about 1 % a sweep and dominate Delta (NOTES.md). ``states``:

    - "leave": Sec. 6.2 as printed: they are ordinary states of S;
    - "forbid": an action that may enter one is not allowed (R = -inf, as leaving S, Eq. 6.12);
    - "teleport": Sec. 6.4.4's virtual state: r moves to the outermost inner interval that
      holds a part of the field, no reward (``robocup.teleport_targets``).

    ``zero_distortion``: the VQ maps' state-value distortion is zero on them, whatever
    ``states`` (``ball_vq.distortion``). It is recorded with the value iteration, so that every
    VQ map of one solved map is built alike."""

    states: str = "leave"
    test: str = "corners"
    zero_distortion: bool = True

    def __post_init__(self):
        if self.states not in OFF_FIELD_STATES:
            raise ValueError(f"off_field.states must be one of {OFF_FIELD_STATES}, "
                             f"got {self.states!r}")
        if self.test not in robocup.OFF_FIELD_TESTS:
            raise ValueError(f"off_field.test must be one of {robocup.OFF_FIELD_TESTS}, "
                             f"got {self.test!r}")

    def to_dict(self) -> dict:
        return {"states": self.states, "test": self.test,
                "zero_distortion": bool(self.zero_distortion)}

    @classmethod
    def from_dict(cls, d: dict | None) -> OffField:
        d = dict(d or {})
        return cls(d.get("states", "leave"), d.get("test", "corners"),
                   bool(d.get("zero_distortion", False)))


def off_field_mask(grid: BallGrid, test: str = "corners") -> np.ndarray:
    """Flat (N,) bool: the state's ball is off the field (``robocup.ball_off_field``)."""
    return robocup.ball_off_field(grid.edges(), test).ravel()


def off_field_operator_args(grid: BallGrid, terminal: np.ndarray, off: OffField) -> dict:
    """The ``FactoredMDP`` keyword arguments of a reading: ``teleport`` or ``forbidden``
    (final states are never forbidden nor teleported)."""
    if off.states == "leave":
        return {}
    mask = off_field_mask(grid, off.test) & ~terminal
    if off.states == "forbid":
        return {"forbidden": mask}
    # by the centre test a cell of the innermost r interval may be off the field with no
    # inner interval to move to: it stays an ordinary state
    target = robocup.teleport_targets(mask.reshape(grid.shape), strict=off.test == "corners")
    return {"teleport": target.ravel()}
