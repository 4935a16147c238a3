"""Continuous simulation of the two-robot scoring task (thesis Sec. 6.4.7-6.4.10, App. A.4).

Two robots A and B (starts row: xa, ya, theta_a, xb, yb, theta_b, ball_x, ball_y) take one
action each per decision; the trial succeeds on a goal and fails on an own goal, on a
collision of the robots (when simulated) or after ``max_decisions`` decisions (180, Sec.
6.4.8). The physics is deterministic, as the thesis's simulator, so no trial draws random
numbers: results do not depend on the number of threads.

Readings of the text (NOTES.md style):
- **Walls** (A.4): no corner walls. A walk is ``robot_motion`` of the action's displacement,
  then the position is clipped into the field rectangle (robot-wall collision). Clipped
  points (robots and balls) are kept 1e-6 mm inside the +x and +y walls so that every point
  has a cell of the half-open grid.
- **Kicks** leave the kicker's pose alone; the ball travels from the kicker's position along
  theta + phi_after to distance r_after (the final-state test's path, ``path_scores``).
  Crossing x = +2100 inside the 600 mm mouth before any other wall is a goal, x = -2100 an
  own goal. Reaching a wall exactly at r_after counts as reaching it.
- **Rebound** (A.4): d = r_after - (distance to the collision point), split by the incidence
  direction into d_v = d |u_normal| and d_h = d u_tangential; the ball stops c_ref d_v inside
  the wall, d_h along it from the collision point, clipped into the field. A ball sliding
  along an end wall past a goal mouth does not score (it stops inside the field).
- **A kick misses** (the ball stays) when the kicker does not have the ball in the kick zone
  (150 <= r < 250, -35 <= phi < 35): a robot cannot kick a ball it is not at. The map's
  factor tables allow kicks only there, so this matters only for made-up maps.
- Walks do not move the ball (no robot-ball collisions, A.4); robots pass through each other
  unless ``collisions``: then a distance under 50 mm after a step fails the trial. A goal in
  the same step wins over a collision.
- **Sees**: ``sees(r, phi)`` of ``relative_ball`` (Table 6.10's domain). Ball search (Sec.
  6.4.7): A TurnLeft, B TurnRight; in the 8-D mode when neither robot sees the ball (names
  kept), in the 5-D modes for each robot that does not see it.
- **8-D roles**: Robot2 is the seeing robot with the smaller r (ties: A). With reverse
  detection (b) this rule is applied to the names as they stand at every decision (Sec.
  6.4.7(b): "When a state is a reverse state in X, a virtual state transition occurs without
  relation to the 8D map"). A REVERSE_CODE then means the DP's swap (Eq. 6.18): when the
  other robot sees the ball the names swap and the map is read at the swapped state, the
  action the backup's P_rev average assumed (``map_swaps``). The map gives nothing to execute
  in two cases, where the thesis's fallback ("a change of Robot1/2 occurs and new Robot2
  chooses Forward") is taken, but never towards a ball the walker does not see: the other
  robot does not see the ball (no swap; the seeing Robot2 walks Forward, Robot1 Stays:
  ``fallback_blind``), or the swapped state is reverse too (Fig. 6.28's loop; the new Robot2,
  who sees the ball, walks Forward: ``fallback_loop``). Without (b) names persist from the
  previous decision (first set by the rule), are swapped when Robot2 does not see the ball
  and Robot1 does, and a REVERSE_CODE swaps them and looks up again, at most twice; a third
  reverse, or a swap to a robot that does not see the ball, is a deadlock: both Stay.
- **Name changes** (Table 6.17: "the changes of Robot1/2 (not by a map but by the
  pre-applied decision making in X)") count the decisions at which the rule in X renames
  the robots as they stood after the previous decision; the map's own swaps at reverse codes
  are counted apart (``events``), search decisions keep the names.
- **Events** (``EVENTS``, per trial): each modelling choice of the DP and how often the
  simulator met it: the swaps and fallbacks above, deadlocks, ball searches, shot decisions
  (a), kicks at final states and their goals, kicks the map chose elsewhere in the kick zone
  and those whose ball met a wall (P_kick assumes it never does, Eq. 6.17), teleport
  look-ups at ball-out codes, the map's walks and those after which the walker lost sight
  of the ball (the DP forbids actions that may lose it, Sec. 6.4.5), states outside the
  grid.
- **Final states** (FINAL_CODE; 5-D maps alike): Robot2 takes the kick with the most goals in
  ``goal_counts`` of its pose cell (ties: the first), Robot1 Stays. BALL_OUT_CODE: r's interval
  is replaced by ``teleport5`` of Robot2's 5-D cell and the map is read again; a ball-out code
  on a cell without a teleport target (a made-up map) makes both robots Stay.
- **Shot decision (a)** (Sec. 6.4.7(a)): before the map, a robot that may kick (Robot2 in the
  8-D mode, each robot in the 5-D modes) with the ball in the kick zone takes the first kick
  (KickForward, KickRight, KickLeft) that scores by this simulator's kick physics.
- **5-D modes**: "5d_two" each robot reads ``policy5`` on its own pose and view; if both kick
  in one decision the nearer robot's kick happens (ties: A) and the other stays. "5d_one":
  robot B is absent (not simulated; its columns of the trajectory are nan).
- **End reasons**: GOAL, OWN_GOAL, COLLISION, or at the cap LOST_BALL (the last decision was a
  ball search), DEADLOCK (the last decision was a deadlock), CAP otherwise.
- **Starts** (``random_starts``): both positions, headings and the ball uniform on the field,
  kept when at least one robot sees the ball; starts from which a kick would score at once are
  kept (no continuous "final" test is stated).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..tasks.robocup import FIELD_X, FIELD_Y, relative_ball, robot_motion
from ..tasks.scoring import (BALL_OUT_CODE, FINAL_CODE, FIRST_KICK, FORWARD, GOAL_HALF_WIDTH,
                             JOINT_ACTIONS, N_JOINT, N_KICKS, REVERSE_CODE, ROBOT1_ACTIONS,
                             ROBOT2_ACTIONS, STAY, ScoringGrid,
                             continuous_index5, continuous_index8, first_wall, sees)
from .ball import Trials

MODES = ("8d", "5d_two", "5d_one")
MODE_8D, MODE_5D_TWO, MODE_5D_ONE = range(3)
GOAL, OWN_GOAL, CAP, COLLISION, LOST_BALL, DEADLOCK = range(6)
REASONS = ("goal", "own_goal", "cap", "collision", "lost_ball", "deadlock")
# per-trial counters of ScoringTrials.events (module docstring, "Events")
EVENTS = ("changes", "map_swaps", "fallback_blind", "fallback_loop", "deadlocks", "searches",
          "shots", "final_kicks", "final_goals", "map_kicks", "map_kick_goals",
          "map_kick_rebounds", "teleports", "map_walks", "map_walks_lost_ball", "outside_grid")
(E_CHANGES, E_MAP_SWAPS, E_FALLBACK_BLIND, E_FALLBACK_LOOP, E_DEADLOCKS, E_SEARCHES, E_SHOTS,
 E_FINAL_KICKS, E_FINAL_GOALS, E_MAP_KICKS, E_MAP_KICK_GOALS, E_MAP_KICK_REBOUNDS, E_TELEPORTS,
 E_MAP_WALKS, E_MAP_WALKS_LOST, E_OUTSIDE) = range(len(EVENTS))
# where a robot's action came from (per robot and decision)
SRC_NONE, SRC_MAP, SRC_FINAL, SRC_SHOT = range(4)
COLLISION_DISTANCE_MM = 50.0          # Sec. 6.4.9
INSIDE_MM = 1e-6                      # clipped points stay this far inside the +x, +y walls
X_MIN, X_MAX = FIELD_X[0], FIELD_X[1] - INSIDE_MM
Y_MIN, Y_MAX = FIELD_Y[0], FIELD_Y[1] - INSIDE_MM
N_ROBOT2_ACTIONS = ROBOT2_ACTIONS.n_actions   # 13: 10 walks, 3 kicks
KICK_TARGETS = np.ascontiguousarray(ROBOT2_ACTIONS.kick_targets[FIRST_KICK:])
R1_DISP = np.ascontiguousarray(ROBOT1_ACTIONS.displacements)
R2_DISP = np.ascontiguousarray(ROBOT2_ACTIONS.displacements)
R1_STAY = STAY
R1_TURN_LEFT = ROBOT1_ACTIONS.index("TurnLeft")
R1_TURN_RIGHT = ROBOT1_ACTIONS.index("TurnRight")


@dataclass
class ScoringTrials(Trials):
    """Per-trial outcome (``Trials``: success, steps, with the success rate and the mean steps
    of the successful trials): ``steps`` counts decisions, ``reason`` indexes ``REASONS``,
    ``changes`` counts changes of Robot1/2 by the rule in X (8-D mode; 0 otherwise, Table
    6.17's measure), ``events`` (n, len(EVENTS)) the counters of ``EVENTS``."""

    reason: np.ndarray
    changes: np.ndarray
    events: np.ndarray = None

    def reason_counts(self) -> dict:
        counts = np.bincount(self.reason, minlength=len(REASONS))
        return dict(zip(REASONS, map(int, counts)))

    def event(self, name: str) -> np.ndarray:
        """Per-trial count of one of ``EVENTS``."""
        return self.events[:, EVENTS.index(name)]

    def fallbacks(self) -> np.ndarray:
        """Decisions per trial at which the map gave nothing to execute (fallbacks of (b) and
        deadlocks without it)."""
        return self.event("fallback_blind") + self.event("fallback_loop") + self.event(
            "deadlocks")

    def role_columns(self) -> dict:
        """The tables' columns on names: Table 6.17's changes (by the rule in X), the map's own
        swaps at reverse codes and the fallbacks, each a mean per trial."""
        return {"mean_changes": float(self.changes.mean()),
                "mean_map_swaps": float(self.event("map_swaps").mean()),
                "mean_fallbacks": float(self.fallbacks().mean())}



def common_mean_steps(trials_list) -> list[float]:
    """Sec. 6.4.9's averaging: each case's mean steps over only the starts from which every
    compared case succeeds (nan for all when there is none)."""
    trials_list = list(trials_list)
    if not trials_list:
        raise ValueError("no trials to compare")
    n = trials_list[0].success.shape
    if any(t.success.shape != n for t in trials_list):
        raise ValueError("the compared cases must run from the same starts")
    common = np.logical_and.reduce([np.asarray(t.success, dtype=bool) for t in trials_list])
    if not common.any():
        return [float("nan")] * len(trials_list)
    return [float(t.steps[common].mean()) for t in trials_list]


# ----------------------------------------------------------------------------- physics
@numba.njit(cache=True)
def clip_to_field(x, y):
    """A point clipped into the field rectangle (just inside the +x and +y walls)."""
    return min(max(x, X_MIN), X_MAX), min(max(y, Y_MIN), Y_MAX)


@numba.njit(cache=True)
def walk(x, y, theta, dx, dy, dtheta):
    """``robot_motion`` then the robot-wall collision: the position clipped into the field."""
    x, y, theta = robot_motion(x, y, theta, dx, dy, dtheta)
    x, y = clip_to_field(x, y)
    return x, y, theta


@numba.njit(cache=True)
def wall_rebound(cx, cy, ux, uy, d, wall, c_ref):
    """App. A.4: where a ball stops that meets a wall at (cx, cy) travelling along the unit
    vector (ux, uy) with ``d`` mm left; ``wall`` 0 for an end wall (x = +-2100), 1 for a side
    wall (y = +-1350). It stops c_ref d_v inside the wall and d_h along it, d_v and d_h the
    normal and tangential parts of d; the point is clipped into the field."""
    if wall == 0:
        bx = cx - np.sign(ux) * c_ref * d * abs(ux)
        by = cy + d * uy
    else:
        by = cy - np.sign(uy) * c_ref * d * abs(uy)
        bx = cx + d * ux
    return clip_to_field(bx, by)


@numba.njit(cache=True)
def kick_ball(x, y, theta, r_after, phi_after, c_ref):
    """(outcome, ball_x, ball_y) of a kick from pose (x, y, theta): outcome +1 goal, -1 own
    goal (the ball then lies on the goal line), 0 the ball stops on the field."""
    a = np.radians(theta + phi_after)
    ux, uy = np.cos(a), np.sin(a)
    t_best, wall, side = first_wall(x, y, ux, uy)
    if wall < 0 or t_best > r_after:
        bx, by = clip_to_field(x + r_after * ux, y + r_after * uy)
        return 0, bx, by
    cx, cy = x + t_best * ux, y + t_best * uy
    if wall == 0 and abs(cy) < GOAL_HALF_WIDTH:
        return side, cx, cy
    bx, by = wall_rebound(cx, cy, ux, uy, r_after - t_best, wall, c_ref)
    return 0, bx, by


@numba.njit(cache=True)
def in_kick_zone(r, phi):
    return 150.0 <= r < 250.0 and -35.0 <= phi < 35.0


@numba.njit(cache=True)
def scoring_kick(x, y, theta, r, phi, targets, c_ref):
    """Shot decision (a): the first kick (0, 1, 2) that scores from the continuous state with
    the ball in the kick zone, -1 if none."""
    if not in_kick_zone(r, phi):
        return -1
    for k in range(targets.shape[0]):
        outcome, _, _ = kick_ball(x, y, theta, targets[k, 0], targets[k, 1], c_ref)
        if outcome == 1:
            return k
    return -1


@numba.njit(cache=True)
def best_kick(goals, ex, ey, et, x, y, theta):
    """The kick with the most goals from the pose's cell (ties: the first)."""
    nx, ny, nt = ex.size - 1, ey.size - 1, et.size - 1
    i = min(max(np.searchsorted(ex, x, side="right") - 1, 0), nx - 1)
    j = min(max(np.searchsorted(ey, y, side="right") - 1, 0), ny - 1)
    tw = (theta + 180.0) % 360.0 - 180.0
    k = min(max(np.searchsorted(et, tw, side="right") - 1, 0), nt - 1)
    c = (i * ny + j) * nt + k
    best = 0
    for kick in range(1, goals.shape[1]):
        if goals[c, kick] > goals[c, best]:
            best = kick
    return best


# ----------------------------------------------------------------------------- decisions
@numba.njit(cache=True)
def _policy5_action(policy5, teleport5, goals, ex, ey, et, er, ep, x, y, th, r, ph, ev):
    """(action, source) of a robot by the 5-D map: an index into Robot2's 13 actions, or -1
    (stay: no action); source SRC_MAP or SRC_FINAL."""
    s = continuous_index5(ex, ey, et, er, ep, x, y, th, r, ph)
    if s < 0:
        ev[E_OUTSIDE] += 1
        return -1, SRC_NONE
    nr, nph = er.size - 1, ep.size - 1
    for _ in range(4):
        code = policy5[s]
        if code < N_ROBOT2_ACTIONS:
            return np.int64(code), SRC_MAP
        if code == FINAL_CODE:
            return FIRST_KICK + best_kick(goals, ex, ey, et, x, y, th), SRC_FINAL
        if code != BALL_OUT_CODE:
            return -1, SRC_NONE
        target = teleport5[s]
        if target < 0:
            return -1, SRC_NONE
        ev[E_TELEPORTS] += 1
        h = (s // nph) % nr
        s += (target - h) * nph
    return -1, SRC_NONE


@numba.njit(cache=True)
def _index8(ex, ey, et, er, ep, pose, view, r2):
    o = 3 * (1 - r2)
    p = 3 * r2
    return continuous_index8(ex, ey, et, er, ep, pose[o], pose[o + 1], pose[o + 2], pose[p],
                             pose[p + 1], pose[p + 2], view[2 * r2], view[2 * r2 + 1])


@numba.njit(cache=True, inline="always")
def _robot2_by_rule(seen, view):
    """Sec. 6.4.1's rule: the seeing robot with the smaller r is Robot2 (ties: A); at least
    one robot sees the ball."""
    return 0 if seen[0] and (not seen[1] or view[0] <= view[2]) else 1


@numba.njit(cache=True)
def _map8_actions(actions8, teleport5, goals, joint, ex, ey, et, er, ep, pose, view, seen,
                  r2, reverse_detection, ev):
    """(Robot2 after the decision, Robot1's action, Robot2's action, Robot2's source) by the
    8-D map (module docstring, "8-D roles"); Robot1's action indexes Robot1's 7, Robot2's
    Robot2's 13; -1 for both: both Stay (a deadlock when the source is SRC_NONE and
    ``ev[E_DEADLOCKS]`` was counted)."""
    nx, ny, nt, nr, nph = ex.size - 1, ey.size - 1, et.size - 1, er.size - 1, ep.size - 1
    swaps = 0
    s = _index8(ex, ey, et, er, ep, pose, view, r2)
    for _ in range(8):
        if s < 0:
            ev[E_OUTSIDE] += 1
            return r2, -1, -1, SRC_NONE
        code = actions8[s]
        if code < N_JOINT:
            return r2, joint[code, 0], joint[code, 1], SRC_MAP
        if code == FINAL_CODE:
            p = 3 * r2
            k = best_kick(goals, ex, ey, et, pose[p], pose[p + 1], pose[p + 2])
            return r2, R1_STAY, FIRST_KICK + k, SRC_FINAL
        if code == BALL_OUT_CODE:
            l = s % nph
            h = (s // nph) % nr
            k2 = (s // (nph * nr)) % nt
            j2 = (s // (nph * nr * nt * nt)) % ny
            i2 = (s // (nph * nr * nt * nt * ny * ny)) % nx
            target = teleport5[(((i2 * ny + j2) * nt + k2) * nr + h) * nph + l]
            if target < 0:
                return r2, -1, -1, SRC_NONE
            ev[E_TELEPORTS] += 1
            s += (target - h) * nph
            continue
        if code == REVERSE_CODE:
            if reverse_detection:
                if not seen[1 - r2]:
                    ev[E_FALLBACK_BLIND] += 1
                    return r2, R1_STAY, FORWARD, SRC_NONE
                if swaps == 1:
                    ev[E_FALLBACK_LOOP] += 1
                    return r2, R1_STAY, FORWARD, SRC_NONE
            elif swaps == 2 or not seen[1 - r2]:
                ev[E_DEADLOCKS] += 1
                return r2, -1, -1, SRC_NONE
            r2 = 1 - r2
            swaps += 1
            ev[E_MAP_SWAPS] += 1
            s = _index8(ex, ey, et, er, ep, pose, view, r2)
            continue
        return r2, -1, -1, SRC_NONE
    ev[E_DEADLOCKS] += 1
    return r2, -1, -1, SRC_NONE


@numba.njit(cache=True)
def _kick_rebounds(x, y, theta, r_after, phi_after):
    """Whether a kick's straight path meets a wall before r_after (a goal aside)."""
    a = np.radians(theta + phi_after)
    t_best, wall, _ = first_wall(x, y, np.cos(a), np.sin(a))
    return wall >= 0 and t_best <= r_after


@numba.njit(cache=True)
def _trial(t, mode, starts, actions8, policy5, teleport5, goals, joint, ex, ey, et, er, ep,
           shot, reverse_detection, collisions, max_decisions, c_ref, record, traj, roles, ev):
    """One trial: (success, decisions, reason, changes); ``ev`` gets the trial's events."""
    two = mode != MODE_5D_ONE
    pose = np.empty(6)
    pose[:] = starts[t, :6]
    bx, by = starts[t, 6], starts[t, 7]
    view = np.zeros(4)
    seen = np.zeros(2, dtype=np.bool_)
    act = np.empty(2, dtype=np.int64)     # per robot: index into its action set
    r1set = np.zeros(2, dtype=np.bool_)   # whether act indexes Robot1's set
    src = np.zeros(2, dtype=np.int64)     # where a Robot2 action came from (SRC_*)
    role = -1
    last_search, last_deadlock = False, False
    step = 0
    while True:
        if record:
            for c in range(6):
                traj[t, step, c] = pose[c] if (two or c < 3) else np.nan
            traj[t, step, 6], traj[t, step, 7] = bx, by
        if step == max_decisions:
            return False, step, LOST_BALL if last_search else (DEADLOCK if last_deadlock
                                                               else CAP), ev[E_CHANGES]
        for q in range(2 if two else 1):
            view[2 * q], view[2 * q + 1] = relative_ball(pose[3 * q], pose[3 * q + 1],
                                                         pose[3 * q + 2], bx, by)
            seen[q] = sees(view[2 * q], view[2 * q + 1])
        if not two:
            seen[1] = False
        last_search = not (seen[0] or seen[1])
        last_deadlock = False
        src[0], src[1] = SRC_NONE, SRC_NONE
        kicker = -1
        if last_search:
            ev[E_SEARCHES] += 1
            act[0], act[1] = R1_TURN_LEFT, R1_TURN_RIGHT
            r1set[0], r1set[1] = True, True
        elif mode == MODE_8D:
            if reverse_detection or role < 0:
                r2 = _robot2_by_rule(seen, view)
            else:
                r2 = role
                if not seen[r2] and seen[1 - r2]:
                    r2 = 1 - r2
            if role >= 0 and r2 != role:
                ev[E_CHANGES] += 1
            k = -1
            if shot:
                p = 3 * r2
                k = scoring_kick(pose[p], pose[p + 1], pose[p + 2], view[2 * r2],
                                 view[2 * r2 + 1], KICK_TARGETS, c_ref)
            if k >= 0:
                a1, a2, source = R1_STAY, FIRST_KICK + k, SRC_SHOT
                ev[E_SHOTS] += 1
            else:
                deadlocks = ev[E_DEADLOCKS]
                r2, a1, a2, source = _map8_actions(
                    actions8, teleport5, goals, joint, ex, ey, et, er, ep, pose, view, seen,
                    r2, reverse_detection, ev)
                last_deadlock = ev[E_DEADLOCKS] > deadlocks
            if a1 < 0:
                a1, a2 = R1_STAY, -1
            act[1 - r2], r1set[1 - r2] = a1, True
            if a2 < 0:
                act[r2], r1set[r2] = R1_STAY, True
            else:
                act[r2], r1set[r2], src[r2] = a2, False, source
            role = r2
            if record:
                roles[t, step] = r2
        else:
            for q in range(2 if two else 1):
                if not seen[q]:
                    act[q], r1set[q] = (R1_TURN_LEFT if q == 0 else R1_TURN_RIGHT), True
                    continue
                p = 3 * q
                k = -1
                if shot:
                    k = scoring_kick(pose[p], pose[p + 1], pose[p + 2], view[2 * q],
                                     view[2 * q + 1], KICK_TARGETS, c_ref)
                if k >= 0:
                    a, source = FIRST_KICK + k, SRC_SHOT
                    ev[E_SHOTS] += 1
                else:
                    a, source = _policy5_action(policy5, teleport5, goals, ex, ey, et, er, ep,
                                                pose[p], pose[p + 1], pose[p + 2], view[2 * q],
                                                view[2 * q + 1], ev)
                if a < 0:
                    act[q], r1set[q] = R1_STAY, True
                else:
                    act[q], r1set[q], src[q] = a, False, source
            if two and not r1set[0] and not r1set[1] and act[0] >= FIRST_KICK \
                    and act[1] >= FIRST_KICK:
                loser = 1 if view[0] <= view[2] else 0
                act[loser], r1set[loser] = R1_STAY, True
        # the step: walks, then the kick (from the kicker's unchanged pose)
        outcome = 0
        for q in range(2 if two else 1):
            p = 3 * q
            if r1set[q]:
                d = R1_DISP[act[q]]
            elif act[q] < FIRST_KICK:
                d = R2_DISP[act[q]]
            else:
                kicker = q
                continue
            pose[p], pose[p + 1], pose[p + 2] = walk(pose[p], pose[p + 1], pose[p + 2], d[0],
                                                     d[1], d[2])
            if src[q] == SRC_MAP:
                ev[E_MAP_WALKS] += 1
                r, ph = relative_ball(pose[p], pose[p + 1], pose[p + 2], bx, by)
                if not sees(r, ph):
                    ev[E_MAP_WALKS_LOST] += 1
        if kicker >= 0 and in_kick_zone(view[2 * kicker], view[2 * kicker + 1]):
            p = 3 * kicker
            k = act[kicker] - FIRST_KICK
            rebounds = _kick_rebounds(pose[p], pose[p + 1], pose[p + 2], KICK_TARGETS[k, 0],
                                      KICK_TARGETS[k, 1])
            outcome, bx, by = kick_ball(pose[p], pose[p + 1], pose[p + 2], KICK_TARGETS[k, 0],
                                        KICK_TARGETS[k, 1], c_ref)
            if src[kicker] == SRC_FINAL:
                ev[E_FINAL_KICKS] += 1
                ev[E_FINAL_GOALS] += 1 if outcome == 1 else 0
            elif src[kicker] == SRC_MAP:
                ev[E_MAP_KICKS] += 1
                ev[E_MAP_KICK_GOALS] += 1 if outcome == 1 else 0
                ev[E_MAP_KICK_REBOUNDS] += 1 if rebounds and outcome == 0 else 0
        step += 1
        done, success, reason = False, False, CAP
        if outcome == 1:
            done, success, reason = True, True, GOAL
        elif outcome == -1:
            done, reason = True, OWN_GOAL
        elif two and collisions and np.hypot(pose[0] - pose[3], pose[1] - pose[4]) \
                < COLLISION_DISTANCE_MM:
            done, reason = True, COLLISION
        if done:
            if record:
                for c in range(6):
                    traj[t, step, c] = pose[c] if (two or c < 3) else np.nan
                traj[t, step, 6], traj[t, step, 7] = bx, by
            return success, step, reason, ev[E_CHANGES]


@numba.njit(cache=True, parallel=True)
def _run_trials(mode, starts, actions8, policy5, teleport5, goals, joint, ex, ey, et, er, ep,
                shot, reverse_detection, collisions, max_decisions, c_ref, record, traj, roles,
                success, steps, reason, changes, events):
    for t in numba.prange(starts.shape[0]):
        s, n, why, ch = _trial(t, mode, starts, actions8, policy5, teleport5, goals, joint, ex,
                               ey, et, er, ep, shot, reverse_detection, collisions,
                               max_decisions, c_ref, record, traj, roles, events[t])
        success[t], steps[t], reason[t], changes[t] = s, n, why, ch


@numba.njit(cache=True)
def _first_bad_code(codes, n_actions, allow_reverse):
    """Index of the first entry that is neither an action below ``n_actions`` nor a code
    (FINAL, BALL_OUT, and REVERSE when allowed); -1 when all are valid."""
    for i in range(codes.size):
        c = codes[i]
        if c < n_actions or c == FINAL_CODE or c == BALL_OUT_CODE:
            continue
        if allow_reverse and c == REVERSE_CODE:
            continue
        return i
    return -1


def _checked_map(codes, size, n_actions, allow_reverse, name):
    if codes is None:
        raise ValueError(f"this mode needs {name}")
    codes = np.asarray(codes)
    if codes.dtype != np.uint8:
        raise ValueError(f"{name} must be uint8, got {codes.dtype}")
    if codes.size != size:
        raise ValueError(f"{name} must have {size} entries for this grid, got {codes.size}")
    codes = np.ascontiguousarray(codes).reshape(-1)
    bad = _first_bad_code(codes, n_actions, allow_reverse)
    if bad >= 0:
        raise ValueError(f"{name}[{bad}] = {codes[bad]} is neither an action nor a code")
    return codes


def run(mode: str, grid: ScoringGrid, starts, *, actions8=None, policy5=None, teleport5,
        goal_counts, shot_decision: bool = True, reverse_detection: bool = True,
        collisions: bool = False, max_decisions: int = 180, c_ref: float = 0.3,
        record: bool = False):
    """Trials from ``starts`` (n, 8): (xa, ya, theta_a, xb, yb, theta_b, ball_x, ball_y).

    ``mode``: "8d" (the joint map ``actions8``, uint8 per 8-D state: joint action 0-72 or
    FINAL/BALL_OUT/REVERSE code), "5d_two" or "5d_one" (``policy5``, uint8 per 5-D state:
    Robot2 action 0-12 or FINAL/BALL_OUT code). ``teleport5`` is ``teleport_targets``' output
    (shape5), ``goal_counts`` ``kick_goal_counts``' (n_x, n_y, n_theta, 3).

    Returns ``ScoringTrials``; with ``record`` also the (n, max_decisions + 1, 8) states
    before each decision and after the last (nan after the end; B's columns nan in "5d_one")
    and the (n, max_decisions + 1) int8 Robot2 of each 8-D decision (0 A, 1 B, -1 none)."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if not isinstance(grid, ScoringGrid):
        raise TypeError("grid must be a ScoringGrid")
    m = MODES.index(mode)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    if starts.ndim != 2 or starts.shape[1] != 8:
        raise ValueError(f"starts must be (n, 8) rows (xa, ya, theta_a, xb, yb, theta_b, "
                         f"ball_x, ball_y), got {starts.shape}")
    if not np.all(np.isfinite(starts[:, :3 if m == MODE_5D_ONE else 6])) \
            or not np.all(np.isfinite(starts[:, 6:])):
        raise ValueError("starts must be finite")
    empty = np.zeros(1, dtype=np.uint8)
    if m == MODE_8D:
        actions8 = _checked_map(actions8, grid.n_states, N_JOINT, True, "actions8")
        policy5 = empty
    else:
        policy5 = _checked_map(policy5, grid.n_states5, N_ROBOT2_ACTIONS, False, "policy5")
        actions8 = empty
    teleport5 = np.asarray(teleport5)
    if teleport5.shape != grid.shape5:
        raise ValueError(f"teleport5 must have shape {grid.shape5}, got {teleport5.shape}")
    teleport5 = np.ascontiguousarray(teleport5, dtype=np.int64).reshape(-1)
    goal_counts = np.asarray(goal_counts)
    want = (grid.n_x, grid.n_y, grid.n_theta, N_KICKS)
    if goal_counts.shape != want:
        raise ValueError(f"goal_counts must have shape {want}, got {goal_counts.shape}")
    goals = np.ascontiguousarray(goal_counts, dtype=np.int64).reshape(-1, N_KICKS)
    max_decisions = int(max_decisions)
    if max_decisions < 0:
        raise ValueError("max_decisions must be non-negative")
    if not 0.0 <= float(c_ref) <= 1.0:
        raise ValueError(f"c_ref must lie in [0, 1], got {c_ref}")
    n = starts.shape[0]
    T = max_decisions + 1
    traj = np.full((n if record else 1, T if record else 1, 8), np.nan)
    roles = np.full((n if record else 1, T if record else 1), -1, dtype=np.int8)
    success = np.zeros(n, dtype=np.bool_)
    steps = np.zeros(n, dtype=np.int64)
    reason = np.zeros(n, dtype=np.int8)
    changes = np.zeros(n, dtype=np.int64)
    events = np.zeros((n, len(EVENTS)), dtype=np.int64)
    _run_trials(m, starts, actions8, policy5, teleport5, goals, JOINT_ACTIONS,
                *grid.edges5(), bool(shot_decision), bool(reverse_detection),
                bool(collisions), max_decisions, float(c_ref), bool(record), traj, roles,
                success, steps, reason, changes, events)
    trials = ScoringTrials(success, steps, reason, changes, events)
    return (trials, traj, roles) if record else trials


def random_starts(n: int, seed: int = 0) -> np.ndarray:
    """``n`` starts (xa, ya, theta_a, xb, yb, theta_b, ball_x, ball_y): positions and the ball
    uniform on the field, headings uniform in [-180, 180), kept when a robot sees the ball."""
    rng = np.random.default_rng(seed)
    out = np.empty((0, 8))
    while out.shape[0] < n:
        m = 2 * (n - out.shape[0]) + 64
        rows = np.column_stack([rng.uniform(*FIELD_X, m), rng.uniform(*FIELD_Y, m),
                                rng.uniform(-180.0, 180.0, m), rng.uniform(*FIELD_X, m),
                                rng.uniform(*FIELD_Y, m), rng.uniform(-180.0, 180.0, m),
                                rng.uniform(*FIELD_X, m), rng.uniform(*FIELD_Y, m)])
        keep = np.array([_sees_any(row) for row in rows], dtype=bool)
        out = np.concatenate([out, rows[keep]])
    return out[:n]


def _sees_any(row) -> bool:
    for q in range(2):
        r, phi = relative_ball(row[3 * q], row[3 * q + 1], row[3 * q + 2], row[6], row[7])
        if sees(r, phi):
            return True
    return False


def start_states(grid: ScoringGrid, starts) -> tuple[np.ndarray, np.ndarray]:
    """The discrete states the trials from ``starts`` begin in: the 8-D state with Robot2 named
    by Sec. 6.4.1's rule (-1 when neither robot sees the ball) and each robot's 5-D state
    (n, 2; -1 where it does not see the ball), for the DP's predictions."""
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    s8 = np.full(starts.shape[0], -1, dtype=np.int64)
    s5 = np.full((starts.shape[0], 2), -1, dtype=np.int64)
    _start_states(starts, *grid.edges5(), s8, s5)
    return s8, s5


@numba.njit(cache=True)
def _start_states(starts, ex, ey, et, er, ep, s8, s5):
    pose = np.empty(6)
    view = np.empty(4)
    for t in range(starts.shape[0]):
        pose[:] = starts[t, :6]
        seen = np.zeros(2, dtype=np.bool_)
        for q in range(2):
            view[2 * q], view[2 * q + 1] = relative_ball(pose[3 * q], pose[3 * q + 1],
                                                         pose[3 * q + 2], starts[t, 6],
                                                         starts[t, 7])
            seen[q] = sees(view[2 * q], view[2 * q + 1])
            if seen[q]:
                s5[t, q] = continuous_index5(ex, ey, et, er, ep, pose[3 * q], pose[3 * q + 1],
                                             pose[3 * q + 2], view[2 * q], view[2 * q + 1])
        if seen[0] or seen[1]:
            r2 = _robot2_by_rule(seen, view)
            s8[t] = _index8(ex, ey, et, er, ep, pose, view, r2)
