"""Two-robot scoring (thesis Sec. 6.3-6.4): the 8-D state space, the 73 joint actions, the
factored tables (Eq. 6.15-6.18), the final and virtual states, and the 5-D map of Sec. 6.4.9.

State (Table 6.10 / 6.12): x1, x2, y1, y2, theta1, theta2, r, phi, the poses of Robot1 and
Robot2 and the ball seen by Robot2, indexed by Eq. 6.20 with the robots' axes interleaved
(strides 43,630,650, 3,116,475, 346,275, 38,475, 2,565, 171, 19, 1 on the thesis's grid).
The 5-D map of Sec. 6.4.9 is Robot2's part alone: (x2, y2, theta2, r, phi), 323,190 states.

Everything here is stored per Robot2 cell (the 5-D grid) or per relative configuration of the
two robots, never per 8-D state: an 8-D state's kind is read off three small tables
(``state_kind``), so the 610,829,100 states need no mask of their own.

Readings of the text (NOTES.md style; the closing note lists the counts each gives):
- **Roles** (Sec. 6.4.1): a robot that sees the ball inside the domain of Table 6.10 may be
  Robot2; of two such robots the one with the smaller r is Robot2.
- **Actions** (Table 6.11) as printed, RightSide/LeftSide with a 0 deg turn. Joint action
  a = 10 i1 + j2 for Robot1's walk i1 (0-6) and Robot2's walk j2 (0-9); a = 70 + k for
  Robot2's kick k with Robot1 Stay (Sec. 6.4.2): M = 73. Ties go to the lowest a.
- **Kick zone**: "Robot2 always chooses a kick when 150 <= r < 250, -35 <= phi < 35" reads
  as kicks only (with Robot1 Stay) in the (r, phi) cells inside that range, walks only
  elsewhere.
- **Kicks** leave Robot2's pose alone and put the ball at (r_after, phi_after) from it
  (Eq. 6.17): one (r, phi) cell, whatever the cell kicked from.
- **Final states** (Sec. 6.4.3): zeta Robot2 poses uniform in the (x2, y2, theta2) cell; a
  kick scores from a pose when the ball's straight path from the robot to its end point
  (r_after along theta2 + phi_after) crosses the sky-blue goal line (x = 2100) inside the
  600 mm mouth before it meets another wall; the cell is final (with any kick-zone (r, phi)
  cell) when one kick scores from more than zeta / 2 of the poses. Final value 0.
- **Ball-out states** (Sec. 6.4.4, Fig. 6.23(a)): a Robot2 cell (x2, y2, theta2, r, phi) whose
  ball lies outside the 4,200 x 2,700 mm rectangle at all 32 corners of the cell (both
  boundary values of each axis). This is the coarse test that gives the thesis's 118,788,390
  exactly. The virtual transition ("teleportation", P_ball_out = 1, no reward) moves r to the
  outermost inner interval whose cell is not ball-out, the interval nearest the wall that
  still holds a part of the field.
- **Reverse states** (Eq. 6.18) depend on (Delta i, Delta j, theta1, theta2, r, phi), Delta
  = Robot1's cell minus Robot2's: 3 values of Delta x and Delta y (300 (Delta i + {-1, 0,
  1})) and both boundary values of theta1, theta2, r, phi, 144 fixed samples. After the
  virtual transition the robots swap names. Sec. 6.4.4: "distances of the ball from Robot1
  and Robot2 are compared from various continuous state x that belongs to s when both of
  the robots can observe the ball. If the average distance from Robot1 is smaller than the
  other, the state s is regarded as a reverse state"; Sec. 6.4.1: a robot whose view lies in
  Table 6.10's domain "can be Robot2", the nearer of two such robots is Robot2. Three
  readings (``REVERSE_TESTS``, config ``scoring.tables.reverse_test``):
  - ``seen_majority`` (default): the comparison is made for a cell where both robots observe
    the ball, read as Robot1 seeing it in more than half of the 144 samples (Robot2 sees it
    in all: its view defines the cell); the cell is reverse when Robot1's mean distance over
    those samples is the smaller. A swap the DP takes as certain is then one the robots can
    make in most of the cell: the simulator swaps only to a robot that sees the ball.
  - ``swap_majority``: Sec. 6.4.1's rule applied sample by sample (Robot1 sees the ball and
    is nearer); reverse when it swaps in more than half of the samples.
  - ``literal``: the sentence alone: the means over the samples where Robot1 sees the ball,
    however few (1 of 144 suffices); the DP then takes swaps the robots cannot make.
  P_rev is the distribution of Robot1's (r, phi) cell over the samples the test averaged
  (for ``swap_majority`` the swapping ones).
- **Precedence**: a state that is several kinds at once is final before ball-out before
  reverse, as the one code per state of Sec. 6.4.6 (255, 254, 253) needs.
- **Losing the ball**: an action whose P_ball row leaves the (r, phi) domain is not allowed
  (R = -inf, Sec. 6.4.5), as in going to ball (Eq. 6.12).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..mdp.factored import FactorTables
from .ball import thesis_r_edges
from . import robocup
from .robocup import (FIELD_X, FIELD_Y, GOAL_WIDTH, ActionTable, interval, pose_table,
                      relative_ball_table)

# Table 6.11(a), in the table's order: (name, delta_x [mm] right, delta_y [mm] forward,
# delta_theta [deg] left)
WALK_ROWS = (
    ("Stay", 0.0, 0.0, 0.0), ("Backward", 0.0, -87.0, 0.0), ("RightSide", 114.0, 0.0, 0.0),
    ("LeftSide", -107.0, 0.0, 0.0), ("Forward", 0.0, 113.0, 0.0),
    ("TurnRight", 20.0, 5.0, -32.5), ("TurnLeft", -15.0, 5.0, 28.0),
    ("ShortForward", 0.0, 66.0, 0.0), ("ShortRollRight", 25.0, 30.0, 18.0),
    ("ShortRollLeft", -25.0, 30.0, -30.0), ("RightForward15", 16.0, 84.0, 2.0),
    ("LeftForward15", -14.0, 102.0, -2.6), ("RightBackward15", 36.0, -94.0, 0.0),
    ("LeftBackward15", -35.0, -95.0, 0.0),
)
# Table 6.11(b): (name, r_after [mm], phi_after [deg])
KICK_ROWS = (("KickForward", 2000.0, 0.0), ("KickRight", 2000.0, -75.0),
             ("KickLeft", 2000.0, 75.0))
WALKS = ActionTable.from_rows(WALK_ROWS)
ROBOT1_ACTIONS = WALKS.subset(("Stay", "Backward", "RightSide", "LeftSide", "Forward",
                               "TurnRight", "TurnLeft"))
ROBOT2_WALKS = WALKS.subset(("Forward", "TurnRight", "TurnLeft", "ShortForward",
                             "ShortRollRight", "ShortRollLeft", "RightForward15",
                             "LeftForward15", "RightBackward15", "LeftBackward15"))
ROBOT2_ACTIONS = ActionTable.from_rows(
    [(n, *d) for n, d in zip(ROBOT2_WALKS.names, ROBOT2_WALKS.displacements)], KICK_ROWS)
N_ROBOT1, N_ROBOT2_WALKS, N_KICKS = 7, 10, 3
STAY = 0                              # Robot1's action while Robot2 kicks
FIRST_KICK = N_ROBOT2_WALKS           # Robot2's kicks are its actions 10, 11, 12
TURN_LEFT, TURN_RIGHT = ROBOT2_ACTIONS.index("TurnLeft"), ROBOT2_ACTIONS.index("TurnRight")
FORWARD = ROBOT2_ACTIONS.index("Forward")


def _joint_actions() -> np.ndarray:
    walks = [(i1, j2) for i1 in range(N_ROBOT1) for j2 in range(N_ROBOT2_WALKS)]
    kicks = [(STAY, FIRST_KICK + k) for k in range(N_KICKS)]
    out = np.array(walks + kicks, dtype=np.int64)
    out.setflags(write=False)
    return out


JOINT_ACTIONS = _joint_actions()      # (73, 2): Robot1's action, Robot2's action
N_JOINT = JOINT_ACTIONS.shape[0]
FIRST_JOINT_KICK = N_ROBOT1 * N_ROBOT2_WALKS   # 70
# Sec. 6.4.6: codes of the states that carry no action in the 8-D map
FINAL_CODE, BALL_OUT_CODE, REVERSE_CODE = 255, 254, 253
N_SYMBOLS = N_JOINT + 3               # Eq. 6.19's M = 76

KICK_ZONE_R = (150.0, 250.0)
KICK_ZONE_PHI = (-35.0, 35.0)
DOMAIN_R = (150.0, 3150.0)            # Table 6.10: where a robot "sees" the ball
DOMAIN_PHI = (-95.0, 95.0)
GOAL_HALF_WIDTH = GOAL_WIDTH / 2.0


def joint_action_names() -> list[str]:
    return [f"{ROBOT1_ACTIONS.names[i]}+{ROBOT2_ACTIONS.names[j]}" for i, j in JOINT_ACTIONS]


# ----------------------------------------------------------------------------- the grid
@dataclass(frozen=True)
class ScoringGrid:
    """Table 6.12: intervals per axis, the same for both robots. x and y are uniform over the
    field; theta uniform over [-180, 180); r and phi given by their edges."""

    n_x: int = 14
    n_y: int = 9
    n_theta: int = 15
    r_edges: tuple = tuple(thesis_r_edges())
    phi_edges: tuple = tuple(np.linspace(-95.0, 95.0, 20))

    def __post_init__(self):
        for name in ("n_x", "n_y", "n_theta"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1")
        for name in ("r_edges", "phi_edges"):
            e = tuple(float(v) for v in getattr(self, name))
            if len(e) < 2 or any(b <= a for a, b in zip(e, e[1:])):
                raise ValueError(f"{name} must be at least two increasing values")
            object.__setattr__(self, name, e)
        if self.r_edges[0] != DOMAIN_R[0] or self.r_edges[-1] != DOMAIN_R[1]:
            raise ValueError(f"r_edges must span the domain {DOMAIN_R} of Table 6.10")
        if self.phi_edges[0] != DOMAIN_PHI[0] or self.phi_edges[-1] != DOMAIN_PHI[1]:
            raise ValueError(f"phi_edges must span the domain {DOMAIN_PHI} of Table 6.10")
        if not self.kick_zone().any():
            raise ValueError("no (r, phi) cell lies inside the kick zone")

    # axes
    def edges5(self) -> tuple[np.ndarray, ...]:
        """Edges of Robot2's axes (x, y, theta, r, phi), the 5-D grid."""
        return (np.linspace(*FIELD_X, self.n_x + 1), np.linspace(*FIELD_Y, self.n_y + 1),
                np.linspace(-180.0, 180.0, self.n_theta + 1), np.array(self.r_edges),
                np.array(self.phi_edges))

    @property
    def shape5(self) -> tuple[int, int, int, int, int]:
        return (self.n_x, self.n_y, self.n_theta, len(self.r_edges) - 1,
                len(self.phi_edges) - 1)

    @property
    def shape8(self) -> tuple[int, ...]:
        """Eq. 6.20's axis order: x1, x2, y1, y2, theta1, theta2, r, phi."""
        nx, ny, nt, nr, nph = self.shape5
        return (nx, nx, ny, ny, nt, nt, nr, nph)

    @property
    def n_states5(self) -> int:
        return int(np.prod(self.shape5))

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape8, dtype=np.int64))

    @property
    def strides8(self) -> np.ndarray:
        s = np.cumprod((1,) + self.shape8[::-1][:-1])[::-1]
        return s.astype(np.int64)

    @property
    def shape_relative(self) -> tuple[int, ...]:
        """(Delta i, Delta j, theta1, theta2, r, phi) of Eq. 6.18: 17,660,025 on the thesis's grid."""
        nx, ny, nt, nr, nph = self.shape5
        return (2 * nx - 1, 2 * ny - 1, nt, nt, nr, nph)

    def kick_zone(self) -> np.ndarray:
        """(n_r, n_phi): the (r, phi) cells inside 150 <= r < 250, -35 <= phi < 35."""
        er, ep = np.array(self.r_edges), np.array(self.phi_edges)
        r_in = (er[:-1] >= KICK_ZONE_R[0] - 1e-9) & (er[1:] <= KICK_ZONE_R[1] + 1e-9)
        p_in = (ep[:-1] >= KICK_ZONE_PHI[0] - 1e-9) & (ep[1:] <= KICK_ZONE_PHI[1] + 1e-9)
        return r_in[:, None] & p_in[None, :]

    def size_bits(self) -> int:
        """Eq. 6.19: N ceil(log2 76) bits, the 73 actions plus the final and virtual symbols."""
        return self.n_states * math.ceil(math.log2(N_SYMBOLS))

    def to_dict(self) -> dict:
        return {"n_x": self.n_x, "n_y": self.n_y, "n_theta": self.n_theta,
                "r_edges": list(self.r_edges), "phi_edges": list(self.phi_edges)}

    @classmethod
    def from_dict(cls, d: dict) -> ScoringGrid:
        d = dict(d)
        for key in ("r_edges", "phi_edges"):
            if key in d:
                d[key] = tuple(d[key])
        return cls(**d)


GRIDS = {
    "thesis": ScoringGrid(),
    # the thesis's headings, r and phi with half as many x and y cells (7 x 5 of 600 x 540
    # mm): 47,131,875 8-D states, for sweep counts between the coarse grid and the thesis's
    "between": ScoringGrid(n_x=7, n_y=5),
    # 6 x 3 cells of the field, 72 deg headings, r and phi cut at the kick zone: 72,900 8-D
    # states, 4 final pose cells and 4 ball-out cells; the whole chain runs in seconds (tests)
    "coarse": ScoringGrid(n_x=6, n_y=3, n_theta=5, r_edges=(150.0, 250.0, 950.0, 3150.0),
                          phi_edges=(-95.0, -35.0, 35.0, 95.0)),
}


def grid_from(name: str) -> ScoringGrid:
    if name not in GRIDS:
        raise ValueError(f"scoring grid must be one of {sorted(GRIDS)}, got {name!r}")
    return GRIDS[name]


# ----------------------------------------------------------------------------- index (Eq. 6.20)
def state_index(grid: ScoringGrid, cells) -> np.ndarray:
    """Flat index of (..., 8) interval indices in Eq. 6.20's order."""
    cells = np.asarray(cells, dtype=np.int64)
    shape = np.array(grid.shape8)
    if np.any((cells < 0) | (cells >= shape)):
        raise ValueError("interval index outside the grid")
    return cells @ grid.strides8


def unravel(grid: ScoringGrid, index) -> np.ndarray:
    """The inverse of ``state_index``: (..., 8) interval indices."""
    index = np.asarray(index, dtype=np.int64)
    if np.any((index < 0) | (index >= grid.n_states)):
        raise ValueError("state index outside the grid")
    return np.stack(np.unravel_index(index, grid.shape8), axis=-1).astype(np.int64)


@numba.njit(cache=True)
def continuous_index8(ex, ey, et, er, ep, x1, y1, t1, x2, y2, t2, r, phi):
    """The 8-D state of two poses and Robot2's view of the ball; -1 outside the grid."""
    ix1, ix2, iy1, iy2 = interval(ex, x1), interval(ex, x2), interval(ey, y1), interval(ey, y2)
    it1 = interval(et, (t1 + 180.0) % 360.0 - 180.0)
    it2 = interval(et, (t2 + 180.0) % 360.0 - 180.0)
    ir, ip = interval(er, r), interval(ep, phi)
    if min(ix1, ix2, iy1, iy2, it1, it2, ir, ip) < 0:
        return -1
    nx, ny, nt, nr, nph = ex.size - 1, ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    return (((((((ix1 * nx + ix2) * ny + iy1) * ny + iy2) * nt + it1) * nt + it2) * nr + ir)
            * nph + ip)


@numba.njit(cache=True)
def _continuous_indices8(ex, ey, et, er, ep, rows, out):
    for n in range(rows.shape[0]):
        v = rows[n]
        out[n] = continuous_index8(ex, ey, et, er, ep, v[0], v[1], v[2], v[3], v[4], v[5],
                                   v[6], v[7])


def continuous_indices8(grid: ScoringGrid, rows) -> np.ndarray:
    """``continuous_index8`` of each row (x1, y1, theta1, x2, y2, theta2, r, phi)."""
    rows = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, 8)
    out = np.empty(rows.shape[0], dtype=np.int64)
    _continuous_indices8(*grid.edges5(), rows, out)
    return out


@numba.njit(cache=True)
def continuous_index5(ex, ey, et, er, ep, x, y, t, r, phi):
    """The 5-D state (x2, y2, theta2, r, phi); -1 outside the grid."""
    ix, iy, ir, ip = interval(ex, x), interval(ey, y), interval(er, r), interval(ep, phi)
    it = interval(et, (t + 180.0) % 360.0 - 180.0)
    if min(ix, iy, it, ir, ip) < 0:
        return -1
    ny, nt, nr, nph = ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    return (((ix * ny + iy) * nt + it) * nr + ir) * nph + ip


@numba.njit(cache=True)
def sees(r, phi):
    """Whether a robot's view of the ball lies in the domain of Table 6.10."""
    return 150.0 <= r < 3150.0 and -95.0 <= phi < 95.0


# ----------------------------------------------------------------------------- kicks and goals
@numba.njit(cache=True)
def first_wall(x0, y0, dx, dy):
    """The first wall line the path (x0, y0) + t (dx, dy), t > 0, meets: (t, wall, side) with
    wall 0 an end wall (x = +-2100, side +1 or -1), 1 a side wall (y = +-1350, side 0), -1
    none (no motion)."""
    t_best, wall, side = np.inf, -1, 0
    if dx > 0.0:
        t_best, wall, side = (FIELD_X[1] - x0) / dx, 0, 1
    elif dx < 0.0:
        t_best, wall, side = (FIELD_X[0] - x0) / dx, 0, -1
    if dy != 0.0:
        t = ((FIELD_Y[1] if dy > 0.0 else FIELD_Y[0]) - y0) / dy
        if t < t_best:
            t_best, wall, side = t, 1, 0
    return t_best, wall, side


@numba.njit(cache=True)
def path_scores(x0, y0, x1, y1):
    """+1 when the straight path from (x0, y0) to (x1, y1) crosses the sky-blue goal line
    (x = 2100) inside the mouth before any other wall, -1 for the yellow goal (x = -2100),
    0 otherwise (it stops on the field or meets a wall first)."""
    dx, dy = x1 - x0, y1 - y0
    t, wall, side = first_wall(x0, y0, dx, dy)
    if wall != 0 or t > 1.0:
        return 0
    if abs(y0 + t * dy) < GOAL_HALF_WIDTH:
        return side
    return 0


@numba.njit(cache=True)
def kick_scores(x, y, theta, r_after, phi_after):
    """Whether a kick from pose (x, y, theta) scores on the straight path of Sec. 6.4.3."""
    a = np.radians(theta + phi_after)
    return path_scores(x, y, x + r_after * np.cos(a), y + r_after * np.sin(a)) == 1


@numba.njit(cache=True, parallel=True)
def _final_cells(ex, ey, et, targets, zeta, seed, goals):
    nx, ny, nt = ex.size - 1, ey.size - 1, et.size - 1
    for c in numba.prange(nx * ny * nt):
        np.random.seed(seed + c)   # one stream per cell: the same counts for any thread count
        i, j, k = c // (ny * nt), (c // nt) % ny, c % nt
        for _ in range(zeta):
            x = ex[i] + np.random.random() * (ex[i + 1] - ex[i])
            y = ey[j] + np.random.random() * (ey[j + 1] - ey[j])
            t = et[k] + np.random.random() * (et[k + 1] - et[k])
            for kick in range(targets.shape[0]):
                if kick_scores(x, y, t, targets[kick, 0], targets[kick, 1]):
                    goals[c, kick] += 1


def kick_goal_counts(grid: ScoringGrid, zeta: int = 100, seed: int = 0) -> np.ndarray:
    """(n_x, n_y, n_theta, 3): goals of each kick from ``zeta`` Robot2 poses per cell."""
    ex, ey, et, _, _ = grid.edges5()
    targets = np.ascontiguousarray(ROBOT2_ACTIONS.kick_targets[FIRST_KICK:])
    goals = np.zeros((grid.n_x * grid.n_y * grid.n_theta, targets.shape[0]), dtype=np.int64)
    _final_cells(ex, ey, et, targets, int(zeta), int(seed), goals)
    return goals.reshape(grid.n_x, grid.n_y, grid.n_theta, -1)


def final_pose_cells(goal_counts: np.ndarray, zeta: int) -> np.ndarray:
    """(n_x, n_y, n_theta) bool: one kick scores from more than zeta / 2 of the poses."""
    return (goal_counts > zeta / 2).any(axis=-1)


def final_mask5(grid: ScoringGrid, final_poses: np.ndarray) -> np.ndarray:
    """Final states of the 5-D grid: a final pose cell with a kick-zone (r, phi) cell."""
    return (final_poses[:, :, :, None, None] & grid.kick_zone()[None, None, None]).ravel()


# ----------------------------------------------------------------------------- ball out
def ball_out_cells(grid: ScoringGrid) -> np.ndarray:
    """(n_x, n_y, n_theta, n_r, n_phi) bool: the ball is outside the 4,200 x 2,700 mm
    rectangle at all 32 corners of the cell (module docstring)."""
    return robocup.ball_off_field(grid.edges5(), "corners")


teleport_targets = robocup.teleport_targets


# ----------------------------------------------------------------------------- factor tables
def robot_table(grid: ScoringGrid, samples: int = 100_000, cutoff: float = 0.01, seed: int = 0):
    """P_robot (Eq. 6.16) over the 14 walks of Table 6.11(a): (ptr, di, dj, k', p) per
    (walk, theta interval)."""
    ex, ey, et, _, _ = grid.edges5()
    return pose_table(ex, ey, et, WALKS.displacements, samples, cutoff, seed)


def ball_table(grid: ScoringGrid, samples: int = 10_000, cutoff: float = 0.01, seed: int = 1):
    """P_ball (Eq. 6.16) over Robot2's 10 walks: (ptr, h', l', p) per (walk, r, phi)."""
    _, _, _, er, ep = grid.edges5()
    return relative_ball_table(er, ep, ROBOT2_WALKS.displacements, samples, cutoff, seed)


def kick_table(grid: ScoringGrid) -> np.ndarray:
    """P_kick (Eq. 6.17): (3, 2) the (r, phi) cell each kick puts the ball in."""
    _, _, _, er, ep = grid.edges5()
    cells = []
    for r_after, phi_after in ROBOT2_ACTIONS.kick_targets[FIRST_KICK:]:
        h, l = interval(er, r_after), interval(ep, phi_after)
        if h < 0 or l < 0:
            raise ValueError("a kick puts the ball outside the (r, phi) domain")
        cells.append((h, l))
    return np.array(cells, dtype=np.int64)


def walk_rows(robot, names, n_theta: int):
    """The P_robot rows (ptr, di, dj, k', p) of the walks ``names``, in that order, one block
    per (walk, theta interval), from ``robot_table``'s rows over the 14 walks."""
    rptr, rdi, rdj, rk, rp = robot
    ptr, parts = [0], []
    for name in names:
        w = WALKS.index(name)
        for k in range(n_theta):
            a, b = rptr[w * n_theta + k], rptr[w * n_theta + k + 1]
            parts.append((rdi[a:b], rdj[a:b], rk[a:b], rp[a:b]))
            ptr.append(ptr[-1] + b - a)
    di, dj, kk, pp = (np.concatenate([p[n] for p in parts]) for n in range(4))
    return (np.array(ptr, dtype=np.int64), di.astype(np.int64), dj.astype(np.int64),
            kk.astype(np.int64), pp.astype(np.float64))


def robot2_factor_tables(grid: ScoringGrid, robot, ball) -> FactorTables:
    """Robot2's 13 actions as the factor tables of the 5-D map (``mdp.factored``): its walks'
    P_robot and P_ball rows outside the kick zone, its kicks (pose unchanged, ball to the
    P_kick cell) inside it. A walk in the kick zone, or a kick outside it, has no rows: not
    allowed. ``robot`` is ``robot_table``'s output (over the 14 walks), ``ball``
    ``ball_table``'s."""
    nt = grid.n_theta
    _, _, _, nr, nph = grid.shape5
    wptr, wdi, wdj, wk, wp = walk_rows(robot, ROBOT2_WALKS.names, nt)
    ptr, di, dj, kk, pp = list(wptr), [wdi], [wdj], [wk], [wp]
    for _ in range(N_KICKS):
        for k in range(nt):
            di.append([0]), dj.append([0]), kk.append([k]), pp.append([1.0])
            ptr.append(ptr[-1] + 1)
    bptr, bh, bl, bp = ball
    zone = grid.kick_zone()
    kicks = kick_table(grid)
    qptr, qh, ql, qp = [0], [], [], []
    for a in range(N_ROBOT2_WALKS + N_KICKS):
        for h in range(nr):
            for l in range(nph):
                if a < N_ROBOT2_WALKS and not zone[h, l]:
                    key = (a * nr + h) * nph + l
                    s, e = bptr[key], bptr[key + 1]
                    qh.append(bh[s:e]), ql.append(bl[s:e]), qp.append(bp[s:e])
                    qptr.append(qptr[-1] + e - s)
                elif a >= N_ROBOT2_WALKS and zone[h, l]:
                    qh.append([kicks[a - N_ROBOT2_WALKS, 0]]), ql.append(
                        [kicks[a - N_ROBOT2_WALKS, 1]]), qp.append([1.0])
                    qptr.append(qptr[-1] + 1)
                else:
                    qptr.append(qptr[-1])

    def cat(parts, dtype):
        return np.concatenate([np.asarray(p) for p in parts]).astype(dtype)

    return FactorTables(grid.shape5, np.array(ptr, dtype=np.int64), cat(di, np.int32),
                        cat(dj, np.int32), cat(kk, np.int32), cat(pp, np.float64),
                        np.array(qptr, dtype=np.int64), cat(qh, np.int32), cat(ql, np.int32),
                        cat(qp, np.float64))


# ----------------------------------------------------------------------------- reverse states
@numba.njit(cache=True)
def _robot1_views(ex, ey, et, er, ep, di, dj, k2, h, l, dist, bearing, r2, cell_r):
    """The 72 (Delta x, Delta y, theta2, r, phi) samples of one group: Robot1's distance to
    the ball, the ball's field bearing from Robot1, Robot2's r and Robot1's r interval (-1:
    outside the domain). Robot1's view depends on theta1 only through phi1 = bearing - theta1."""
    wx, wy = ex[1] - ex[0], ey[1] - ey[0]
    n = 0
    for ux in range(3):
        dx = wx * (di + ux - 1)
        for uy in range(3):
            dy = wy * (dj + uy - 1)
            for bt in range(2):
                for br in range(2):
                    for bp in range(2):
                        r = er[h + br]
                        a = np.radians(et[k2 + bt] + ep[l + bp])
                        bx, by = r * np.cos(a) - dx, r * np.sin(a) - dy
                        dist[n] = np.hypot(bx, by)
                        bearing[n] = np.degrees(np.arctan2(by, bx))
                        r2[n] = r
                        cell_r[n] = interval(er, dist[n])
                        n += 1


REVERSE_TESTS = ("literal", "seen_majority", "swap_majority")   # module docstring
LITERAL, SEEN_MAJORITY, SWAP_MAJORITY = range(3)


def reverse_test_code(name: str) -> int:
    if name not in REVERSE_TESTS:
        raise ValueError(f"reverse test must be one of {REVERSE_TESTS}, got {name!r}")
    return REVERSE_TESTS.index(name)


@numba.njit(cache=True)
def _robot1_cells(ep, t1_lo, t1_hi, dist, bearing, r2, cell_r, test, counts, touched):
    """Robot1's (r, phi) cells over the 144 samples of one configuration (the 72 views at
    both boundary values of theta1) and whether the configuration is reverse by ``test``.
    The histogram holds the samples P_rev is drawn from: where Robot1 sees the ball (for
    SWAP_MAJORITY where it also is nearer than Robot2). Returns (cells touched, samples in the
    histogram, reverse, samples where Robot1 sees the ball); ``touched`` lists the cells,
    ``counts`` holds their counts (the caller resets them)."""
    nph = ep.size - 1
    n_samples = 2 * dist.size
    n_touched, total, seen, swaps = 0, 0, 0, 0
    sum1, sum2 = 0.0, 0.0
    for bt1 in range(2):
        t1 = t1_lo if bt1 == 0 else t1_hi
        for m in range(dist.size):
            if cell_r[m] < 0:
                continue
            p1 = (bearing[m] - t1 + 180.0) % 360.0 - 180.0
            l1 = interval(ep, p1)
            if l1 < 0:
                continue
            seen += 1
            sum1 += dist[m]
            sum2 += r2[m]
            nearer = dist[m] < r2[m]
            if nearer:
                swaps += 1
            if test == SWAP_MAJORITY and not nearer:
                continue
            c = cell_r[m] * nph + l1
            if counts[c] == 0:
                touched[n_touched] = c
                n_touched += 1
            counts[c] += 1
            total += 1
    if test == LITERAL:
        reverse = seen > 0 and sum1 < sum2
    elif test == SEEN_MAJORITY:
        reverse = 2 * seen > n_samples and sum1 < sum2
    else:
        reverse = 2 * swaps > n_samples
    return n_touched, total, reverse, seen


@numba.njit(cache=True, parallel=True)
def _reverse_pass(ex, ey, et, er, ep, test, reverse, n_rows, n_seen, ptr, rev_cell, rev_count,
                  rev_total, fill):
    """Over all configurations (Delta i, Delta j, theta1, theta2, r, phi), one group of
    theta1 values per thread step. Pass 1 (``fill`` False) sets ``reverse``, ``n_rows`` and
    ``n_seen`` (samples where Robot1 sees the ball); pass 2 writes the P_rev rows of reverse
    configurations at ``ptr``."""
    nx, ny, nt, nr, nph = ex.size - 1, ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    n_groups = (2 * nx - 1) * (2 * ny - 1) * nt * nr * nph
    for g in numba.prange(n_groups):
        ii = g // ((2 * ny - 1) * nt * nr * nph)
        jj = (g // (nt * nr * nph)) % (2 * ny - 1)
        k2, h, l = (g // (nr * nph)) % nt, (g // nph) % nr, g % nph
        dist, bearing, r2 = np.empty(72), np.empty(72), np.empty(72)
        cell_r = np.empty(72, dtype=np.int64)
        _robot1_views(ex, ey, et, er, ep, ii - (nx - 1), jj - (ny - 1), k2, h, l, dist,
                      bearing, r2, cell_r)
        counts = np.zeros(nr * nph, dtype=np.int64)
        touched = np.empty(144, dtype=np.int64)
        for k1 in range(nt):
            c = ((((ii * (2 * ny - 1) + jj) * nt + k1) * nt + k2) * nr + h) * nph + l
            n_touched, total, rev, seen = _robot1_cells(ep, et[k1], et[k1 + 1], dist, bearing,
                                                        r2, cell_r, test, counts, touched)
            if not fill:
                reverse[c] = rev
                n_rows[c] = n_touched if rev else 0
                n_seen[c] = seen
            elif rev:
                rev_total[c] = total
                for e in range(n_touched):
                    rev_cell[ptr[c] + e] = touched[e]
                    rev_count[ptr[c] + e] = counts[touched[e]]
            for e in range(n_touched):
                counts[touched[e]] = 0


@dataclass
class ReverseTable:
    """Reverse configurations and P_rev (Eq. 6.18), on the relative index of
    ``ScoringGrid.shape_relative``: for reverse configuration c its rows ``ptr[c]:ptr[c+1]``
    give Robot1's (r, phi) cell (flat, r * n_phi + phi) and its count among the ``total[c]``
    samples where Robot1 sees the ball: P_rev = count / total."""

    reverse: np.ndarray   # (n_configs,) bool
    ptr: np.ndarray       # (n_configs + 1,) int64
    cell: np.ndarray      # (rows,) int16
    count: np.ndarray     # (rows,) uint8
    total: np.ndarray     # (n_configs,) uint8

    @property
    def n_rows(self) -> int:
        return int(self.ptr[-1])

    def probabilities(self) -> np.ndarray:
        key = np.repeat(np.arange(self.total.size), np.diff(self.ptr))
        return self.count / self.total[key].astype(np.float64)


def _reverse_flags(grid: ScoringGrid, test: int):
    ex, ey, et, er, ep = grid.edges5()
    n = int(np.prod(grid.shape_relative))
    reverse = np.zeros(n, dtype=np.bool_)
    n_rows = np.zeros(n, dtype=np.int64)
    n_seen = np.zeros(n, dtype=np.uint8)
    none8, none16 = np.empty(0, dtype=np.uint8), np.empty(0, dtype=np.int16)
    _reverse_pass(ex, ey, et, er, ep, test, reverse, n_rows, n_seen, np.zeros(1, np.int64),
                  none16, none8, none8, False)
    return reverse, n_rows, n_seen


def reverse_table(grid: ScoringGrid, test: str = "seen_majority") -> ReverseTable:
    """The reverse configurations and P_rev by the fixed 144 samples and the reverse test
    ``test`` (one of ``REVERSE_TESTS``, module docstring)."""
    code = reverse_test_code(test)
    ex, ey, et, er, ep = grid.edges5()
    reverse, n_rows, _ = _reverse_flags(grid, code)
    n = reverse.size
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(n_rows, out=ptr[1:])
    del n_rows
    cell = np.empty(int(ptr[-1]), dtype=np.int16)
    count = np.empty(int(ptr[-1]), dtype=np.uint8)
    total = np.zeros(n, dtype=np.uint8)
    none8 = np.empty(0, dtype=np.uint8)
    _reverse_pass(ex, ey, et, er, ep, code, reverse, none8.astype(np.int64), none8, ptr, cell,
                  count, total, True)
    return ReverseTable(reverse, ptr, cell, count, total)


def reverse_test_counts(grid: ScoringGrid, test: str) -> dict:
    """What the reverse test ``test`` gives on ``grid`` without building P_rev: reverse
    configurations, 8-D states on a reverse configuration, P_rev rows, and how many reverse
    configurations have Robot1 seeing the ball in fewer than half / all of the 144 samples."""
    reverse, n_rows, n_seen = _reverse_flags(grid, reverse_test_code(test))
    seen = n_seen[reverse].astype(np.int64)
    return {"reverse_test": test, "reverse_configurations": int(reverse.sum()),
            "reverse_states": reverse_state_count(grid, reverse),
            "P_rev_rows": int(n_rows.sum()),
            "robot1_sees_in_under_half": int((2 * seen < 144).sum()),
            "robot1_sees_in_all": int((seen == 144).sum())}


# ----------------------------------------------------------------------------- kinds of 8-D state
ORDINARY, FINAL, BALL_OUT, REVERSE = 0, 1, 2, 3
KIND_NAMES = ("ordinary", "final", "ball_out", "reverse")


@numba.njit(cache=True)
def state_kind(s, shape, final5, out5, reverse):
    """Kind of 8-D state s (ORDINARY, FINAL, BALL_OUT, REVERSE), final before ball-out before
    reverse; ``final5``, ``out5`` on the 5-D grid, ``reverse`` on the relative index."""
    nx, ny, nt, nr, nph = shape[0], shape[2], shape[4], shape[6], shape[7]
    l = s % nph
    h = (s // nph) % nr
    k2 = (s // (nph * nr)) % nt
    k1 = (s // (nph * nr * nt)) % nt
    j2 = (s // (nph * nr * nt * nt)) % ny
    j1 = (s // (nph * nr * nt * nt * ny)) % ny
    i2 = (s // (nph * nr * nt * nt * ny * ny)) % nx
    i1 = s // (nph * nr * nt * nt * ny * ny * nx)
    s5 = (((i2 * ny + j2) * nt + k2) * nr + h) * nph + l
    if final5[s5]:
        return FINAL
    if out5[s5]:
        return BALL_OUT
    c = (((((i1 - i2 + nx - 1) * (2 * ny - 1) + j1 - j2 + ny - 1) * nt + k1) * nt + k2) * nr
         + h) * nph + l
    if reverse[c]:
        return REVERSE
    return ORDINARY


@numba.njit(cache=True, parallel=True)
def _count_kinds(shape, final5, out5, reverse, out):
    nx = shape[0]
    per = 1
    for d in range(1, 8):
        per *= shape[d]
    counts = np.zeros((nx, 4), dtype=np.int64)
    for i1 in numba.prange(nx):
        for s in range(i1 * per, (i1 + 1) * per):
            counts[i1, state_kind(s, shape, final5, out5, reverse)] += 1
    for i1 in range(nx):
        for k in range(4):
            out[k] += counts[i1, k]


def count_kinds(grid: ScoringGrid, final5, out5, reverse) -> dict:
    """States of each kind over the whole 8-D grid (final before ball-out before reverse)."""
    out = np.zeros(4, dtype=np.int64)
    _count_kinds(np.array(grid.shape8, dtype=np.int64), np.ascontiguousarray(final5, bool),
                 np.ascontiguousarray(out5, bool), np.ascontiguousarray(reverse, bool), out)
    return dict(zip(KIND_NAMES, map(int, out)))


def reverse_state_count(grid: ScoringGrid, reverse) -> int:
    """8-D states whose configuration is reverse, whatever else they are: a configuration
    (Delta i, Delta j, ...) occurs for (n_x - |Delta i|)(n_y - |Delta j|) pairs of cells."""
    nx, ny = grid.n_x, grid.n_y
    r = np.asarray(reverse).reshape(2 * nx - 1, 2 * ny - 1, -1).sum(axis=2)
    wx = nx - np.abs(np.arange(-(nx - 1), nx))
    wy = ny - np.abs(np.arange(-(ny - 1), ny))
    return int((r * wx[:, None] * wy[None, :]).sum())
