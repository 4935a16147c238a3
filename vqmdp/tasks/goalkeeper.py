"""RoboCup goalkeeper (thesis App. C): the going-to-ball model (Sec. 6.2) on the goal area, with
ball-invisible states, fixed final values and penalties.

State (Table C.1(a)): x in [1000, 2400) mm in 14 cells of 100 mm (the sky-blue goal's line is
x = 2100; the goal is 300 mm deep), y in [-1350, 1350) in 27, theta in 18 cells of 20 deg,
r in [120, 2020) in 19 cells of 100 mm, phi in [-92, 92] in 23 cells of 8 deg: 2,973,348
states (i, j, k, h, l) in Eq. 6.1's order, then one ball-invisible state per pose cell
(i, j, k), 6,804, stored after them (``FactoredMDP``'s invisible block): 2,980,152 in all.
Frames, motion and the Monte Carlo tables are the RoboCup ground's (``tasks.robocup``); the
ball does not move.

Readings (NOTES.md, "Goalkeeper"):
- Actions. Table C.3 "adds six kinds" to going to ball's 38, but four of them repeat a34-a37
  (same names, same displacements); the count in the text is lost. ``action_set`` "distinct"
  (the default) has the 40 distinct actions, Backward and ShortBackward as a38, a39;
  "with_repeats" has 44, the repeats renamed ``<name>_C3``. A repeat has the same rows as its
  original and ties go to the lower index, so both give the same values and map (tested).
- Absolute-value bars lost in Table C.1: |x - 2200| < 100, |y| < 100, |theta| > 150,
  |phi| < 12, |phi| < 45, |theta| > 135, |phi_G| > 135 in (b); |phi| <= 92, |phi'| > 92,
  |phi'_G| > 30 in (c). phi_G is the direction of (2100, 0) from the forward axis.
- Final states (b) are tested at cell centres, as the text says: (i) the ball-invisible states
  near the goal's centre facing the field, value -15; (ii) the visible states on the goal line
  facing the field with the ball ahead or the robot between ball and goal, -10; (iii) the ball
  close ahead with the robot facing the field or its back to the goal, 0. A cell meeting (ii)
  and (iii) takes the better value, 0 (it is final either way). Values are fixed costs:
  cost = -value.
- Penalties (c) are costs of each step: 1 for the action; 5 more when a visible ball is lost
  from view (|phi'| > 92 from |phi| <= 92); 5 more when the successor is ball-invisible, its
  cell centre has x' < 2100 and |phi'_G| > 30 (from visible or invisible states alike); and a
  successor outside S costs 250 more and ends the trial, in place of (2) and (3), which speak
  of states. "Outside S": the pose leaves the x, y range, or the ball is nearer than 120 mm (a
  collision, at any phi'), or the ball is in view (|phi'| <= 92) but 2020 mm away or more.
  A ball out of view at r' >= 120 is a ball-invisible state, whatever r'.
- Ball-invisible states move by P_robot alone and stay invisible: without ball dynamics the
  model cannot make the ball reappear (the simulator can: ``sim.goalkeeper``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..grid import Grid
from ..mdp import factored as fm
from . import robocup
from .ball import ACTIONS as BALL_ACTIONS
from .robocup import GOAL, ActionTable, interval, pose_ball_grid, relative_ball, wrap_deg

# Table C.3: (delta_x [mm] to the right, delta_y [mm] forward, delta_theta [deg] to the left)
ADDED_ACTIONS = (
    ("Backward", 0.0, -87.0, 0.0), ("ShortBackward", 0.0, -46.0, 0.0),
    ("RightForwardTurnLeft", 30.0, 50.0, 17.0), ("LeftForwardTurnRight", -25.0, 70.0, -15.0),
    ("RightForwardTurnRight", 92.0, 80.0, -15.0), ("LeftForwardTurnLeft", -100.0, 80.0, 15.0),
)
ACTION_SETS = ("distinct", "with_repeats")
REPEAT_SUFFIX = "_C3"

# Table C.1(b): final kinds and values [steps]; Table C.1(c): penalties [steps]
FINAL_KINDS = ("none", "i", "ii", "iii")
FINAL_VALUES = {"i": -15.0, "ii": -10.0, "iii": 0.0}
STEP_PENALTY = 1.0
LOST_PENALTY = 5.0        # (2)
OWN_GOAL_PENALTY = 5.0    # (3)
OUT_PENALTY = 250.0       # (4)
OWN_GOAL_X = 2100.0       # (3): x' < 2100
OWN_GOAL_BEARING = 30.0   # (3): |phi'_G| > 30


def action_table(action_set: str = "distinct") -> ActionTable:
    """Going to ball's 38 actions and Table C.3's: 40 distinct, or 44 with the repeats."""
    if action_set not in ACTION_SETS:
        raise ValueError(f"action_set must be one of {ACTION_SETS}, got {action_set!r}")
    names = {row[0] for row in BALL_ACTIONS}
    added = [row for row in ADDED_ACTIONS if row[0] not in names]
    if action_set == "with_repeats":
        added = [(row[0] + REPEAT_SUFFIX if row[0] in names else row[0], *row[1:])
                 for row in ADDED_ACTIONS]
    return ActionTable.from_rows(tuple(BALL_ACTIONS) + tuple(added))


@dataclass(frozen=True)
class GoalkeeperGrid:
    """Discretisation of Table C.1(a): uniform x, y, theta, phi cells and r edges."""

    n_x: int = 14
    x_range: tuple = (1000.0, 2400.0)
    n_y: int = 27
    y_range: tuple = (-1350.0, 1350.0)
    n_theta: int = 18
    r_edges: tuple = tuple(np.linspace(120.0, 2020.0, 20))
    n_phi: int = 23
    phi_range: tuple = (-92.0, 92.0)
    action_set: str = "distinct"

    def __post_init__(self):
        if self.action_set not in ACTION_SETS:
            raise ValueError(f"action_set must be one of {ACTION_SETS}, got {self.action_set!r}")
        for name in ("n_x", "n_y", "n_theta", "n_phi"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1")
        for name in ("x_range", "y_range", "r_edges", "phi_range"):
            object.__setattr__(self, name, tuple(float(e) for e in getattr(self, name)))

    @property
    def grid(self) -> Grid:
        """The visible states' grid (the invisible block is outside it)."""
        return pose_ball_grid(self.x_range, self.n_x, self.y_range, self.n_y, self.n_theta,
                              self.r_edges, self.phi_range, self.n_phi)

    @property
    def shape(self) -> tuple[int, int, int, int, int]:
        return (self.n_x, self.n_y, self.n_theta, len(self.r_edges) - 1, self.n_phi)

    @property
    def n_visible(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_invisible(self) -> int:
        return self.n_x * self.n_y * self.n_theta

    @property
    def n_states(self) -> int:
        return self.n_visible + self.n_invisible

    @property
    def actions(self) -> ActionTable:
        return action_table(self.action_set)

    def edges(self) -> tuple[np.ndarray, ...]:
        return tuple(np.ascontiguousarray(a.edges) for a in self.grid.axes)

    def centres(self) -> tuple[np.ndarray, ...]:
        return tuple((e[:-1] + e[1:]) / 2 for e in self.edges())

    def to_dict(self) -> dict:
        return {"n_x": self.n_x, "x_range": list(self.x_range), "n_y": self.n_y,
                "y_range": list(self.y_range), "n_theta": self.n_theta,
                "r_edges": list(self.r_edges), "n_phi": self.n_phi,
                "phi_range": list(self.phi_range), "action_set": self.action_set}

    @classmethod
    def from_dict(cls, d: dict) -> GoalkeeperGrid:
        d = dict(d)
        for key in ("x_range", "y_range", "r_edges", "phi_range"):
            if key in d:
                d[key] = tuple(d[key])
        return cls(**d)


GRIDS = {
    "thesis": GoalkeeperGrid(),
    # a small grid for tests and CI: every final kind and penalty occurs on it (tested)
    "coarse": GoalkeeperGrid(n_x=4, x_range=(2000.0, 2400.0), n_y=3, n_theta=9,
                             r_edges=(120.0, 220.0, 1020.0, 2020.0), n_phi=3),
}


def grid_from(spec, action_set: str | None = None) -> GoalkeeperGrid:
    """A named grid ("thesis", "coarse") or a dict, optionally with another action set."""
    if isinstance(spec, str):
        if spec not in GRIDS:
            raise ValueError(f"goalkeeper grid must be one of {sorted(GRIDS)}, got {spec!r}")
        grid = GRIDS[spec]
    else:
        grid = GoalkeeperGrid.from_dict(spec)
    if action_set is not None and action_set != grid.action_set:
        grid = GoalkeeperGrid.from_dict({**grid.to_dict(), "action_set": action_set})
    return grid


def blocking_width_choices(grid: GoalkeeperGrid, n_parts: int):
    """Every divisor of each axis of a partition along theta (``n_parts`` slabs), as the
    blocking widths of the compressed maps (``tasks.ball_blockings.blockings``)."""
    shape = list(grid.shape)
    shape[2] //= n_parts
    return tuple(tuple(w for w in range(1, n + 1) if n % w == 0) for n in shape)


# ----------------------------------------------------------------------------- final states
def goal_bearing(x, y, theta) -> np.ndarray:
    """phi_G [deg]: the direction of the goal's centre (2100, 0) from the forward axis."""
    return wrap_deg(np.degrees(np.arctan2(GOAL[1] - y, GOAL[0] - x)) - theta)


def _pose_centres(grid: GoalkeeperGrid):
    cx, cy, ct, _, _ = grid.centres()
    return np.meshgrid(cx, cy, ct, indexing="ij")  # (nx, ny, nt) each


def final_kinds(grid: GoalkeeperGrid) -> np.ndarray:
    """Table C.1(b) at cell centres: per state (visible, then invisible) 0 (not final) or the
    index of its kind in ``FINAL_KINDS``; a visible cell meeting (ii) and (iii) is (iii)."""
    x, y, th = _pose_centres(grid)
    _, _, _, cr, cp = grid.centres()
    phi_g = goal_bearing(x, y, th)
    kind_i = (np.abs(x - 2200.0) < 100.0) & (np.abs(y) < 100.0) & (np.abs(th) > 150.0)
    pose_ii = (2100.0 < x) & (x < 2200.0) & (np.abs(th) > 150.0)
    y5, p5 = y[..., None, None], cp[None, None, None, None, :]
    kind_ii = pose_ii[..., None, None] & ((np.abs(p5) < 12.0) | ((p5 < 0.0) & (y5 > 50.0))
                                          | ((p5 > 0.0) & (y5 < -50.0)))
    ball_iii = (np.abs(cp)[None, :] < 45.0) & (cr[:, None] < 200.0)
    pose_iii = (np.abs(th) > 135.0) | (np.abs(phi_g) > 135.0)
    kind_iii = pose_iii[..., None, None] & ball_iii[None, None, None]
    visible = np.where(kind_iii, 3, np.where(kind_ii, 2, 0)).astype(np.int8)
    invisible = np.where(kind_i, 1, 0).astype(np.int8)
    return np.concatenate([visible.ravel(), invisible.ravel()])


def terminal_costs(kinds: np.ndarray) -> np.ndarray:
    """Fixed-point cost (-value / COST_UNIT) of each state's final kind; 0 where not final."""
    per_kind = np.array([0.0] + [-FINAL_VALUES[k] for k in FINAL_KINDS[1:]]) / fm.COST_UNIT
    return np.round(per_kind[kinds]).astype(np.uint16)


def own_goal_cells(grid: GoalkeeperGrid) -> np.ndarray:
    """(3) per pose cell (flat (i, j, k)): x' < 2100 and |phi'_G| > 30 at the cell centre."""
    x, y, th = _pose_centres(grid)
    return ((x < OWN_GOAL_X) & (np.abs(goal_bearing(x, y, th)) > OWN_GOAL_BEARING)).ravel()


# ----------------------------------------------------------------------------- tables, operator
def factor_tables(grid: GoalkeeperGrid, robot_samples: int = 100_000,
                  ball_samples: int = 10_000, cutoff: float = 0.01,
                  seed: int = 0) -> fm.FactorTables:
    """P_robot and P_ball as for going to ball (Eq. 6.9-6.10), a ball leaving the phi range
    being out of view (``LOST``); the ball table's seed ``seed + 1``. Monte Carlo runs over
    the 40 distinct actions; a repeat of "with_repeats" shares its original's rows."""
    distinct = action_table("distinct")
    tables = robocup.factor_tables(grid.edges(), distinct.displacements, robot_samples,
                                   ball_samples, cutoff, seed, lost_beyond_phi=True)
    names = grid.actions.names
    if names == distinct.names:
        return tables
    return tables.of_actions([distinct.index(n.removesuffix(REPEAT_SUFFIX)) for n in names])


def operator(grid: GoalkeeperGrid, tables: fm.FactorTables, kinds=None) -> fm.FactoredMDP:
    """The factored operator with Table C.1's final values and penalties."""
    kinds = final_kinds(grid) if kinds is None else kinds
    unit = 1.0 / fm.COST_UNIT
    return fm.FactoredMDP(tables, kinds > 0, terminal_cost=terminal_costs(kinds),
                          out_cost=round(OUT_PENALTY * unit), invisible=True,
                          lost_cost=round(LOST_PENALTY * unit),
                          invisible_cost=np.where(own_goal_cells(grid),
                                                  round(OWN_GOAL_PENALTY * unit), 0))


# ----------------------------------------------------------------------------- continuous index
@numba.njit(cache=True)
def state_index(ex, ey, et, er, ep, x, y, theta, r, phi):
    """The state of a continuous (x, y, theta) and a ball at (r, phi) (r = nan: no ball
    seen): a visible state, the pose's invisible state when the ball is out of view (phi
    outside the range, r at least the first r edge), or -1 outside S."""
    ix, iy, it = interval(ex, x), interval(ey, y), interval(et, wrap_deg(theta))
    if ix < 0 or iy < 0 or it < 0:
        return -1
    ny, nt, nr, nph = ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    pose = (ix * ny + iy) * nt + it
    n_visible = (ex.size - 1) * ny * nt * nr * nph
    if np.isnan(r):
        return n_visible + pose
    ir, ip = interval(er, r), interval(ep, phi)
    if ir >= 0 and ip >= 0:
        return pose * nr * nph + ir * nph + ip
    if ip < 0 and r >= er[0]:
        return n_visible + pose
    return -1


@numba.njit(cache=True)
def state_of_ball(ex, ey, et, er, ep, x, y, theta, bx, by):
    """``state_index`` of a ball at field position (bx, by) (nan: none)."""
    if np.isnan(bx):
        return state_index(ex, ey, et, er, ep, x, y, theta, np.nan, 0.0)
    r, phi = relative_ball(x, y, theta, bx, by)
    return state_index(ex, ey, et, er, ep, x, y, theta, r, phi)
