"""vqmdp.sim.scoring: the continuous two-robot simulator of Sec. 6.4.7-6.4.10 and App. A.4,
checked against hand computations on GRIDS["coarse"]."""
from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.sim import scoring as sim
from vqmdp.tasks import scoring as task
from vqmdp.tasks.robocup import ball_field_position, relative_ball

GRID = task.GRIDS["coarse"]
EDGES = GRID.edges5()
KICK_FORWARD_JOINT = task.FIRST_JOINT_KICK          # 70: Robot1 Stay, Robot2 KickForward
FORWARD_FORWARD_JOINT = 10 * 4 + task.FORWARD        # 40: both Forward
STAY_FORWARD_JOINT = 10 * task.STAY + task.FORWARD   # 0: Robot1 Stay, Robot2 Forward


@pytest.fixture(scope="module")
def teleport5():
    return task.teleport_targets(task.ball_out_cells(GRID))


def forward_best():
    """goal_counts under which KickForward is every cell's best kick."""
    g = np.zeros((GRID.n_x, GRID.n_y, GRID.n_theta, 3), dtype=np.int64)
    g[..., 0] = 5
    return g


def uniform8(code):
    return np.full(GRID.n_states, code, dtype=np.uint8)


def uniform5(code):
    return np.full(GRID.n_states5, code, dtype=np.uint8)


def run(mode, starts, teleport5, **kw):
    kw.setdefault("goal_counts", forward_best())
    return sim.run(mode, GRID, np.atleast_2d(np.asarray(starts, dtype=float)),
                   teleport5=teleport5, **kw)


# ----------------------------------------------------------------------------- rebound (A.4)
def test_rebound_straight_into_a_side_wall():
    # from (1500, 1000) heading 90: y = 1350 after 350 mm, d = 1650 all normal to the wall
    assert_allclose(sim.wall_rebound(1500.0, 1350.0, 0.0, 1.0, 1650.0, 1, 0.3), (1500.0, 855.0))
    outcome, bx, by = sim.kick_ball(1500.0, 1000.0, 90.0, 2000.0, 0.0, 0.3)
    assert outcome == 0
    assert_allclose((bx, by), (1500.0, 1350.0 - 0.3 * 1650.0), atol=1e-9)


def test_rebound_oblique_off_an_end_wall_outside_the_mouth():
    # from (1000, 0) at 30 deg: x = 2100 after 1100 / cos 30 = 1270.2 mm at y = 1100 tan 30 =
    # 635.1 (outside the mouth); d = 2000 - 1270.2, d_v = d cos 30, d_h = d sin 30
    outcome, bx, by = sim.kick_ball(1000.0, 0.0, 30.0, 2000.0, 0.0, 0.3)
    assert outcome == 0
    d = 2000.0 - 1100.0 / math.cos(math.radians(30.0))
    assert_allclose(1100.0 * math.tan(math.radians(30.0)) + d * 0.5, 1000.0)
    assert_allclose((bx, by), (2100.0 - 0.3 * d * math.cos(math.radians(30.0)), 1000.0))
    assert_allclose(bx, 2100.0 - 0.3 * (1000.0 * math.sqrt(3.0) - 1100.0))


def test_rebound_sliding_past_the_corner_is_clipped():
    # from (1900, 1200) at 45 deg: y = 1350 first (150 sqrt 2 mm) at x = 2050; d = 2000 -
    # 150 sqrt 2, d_v = d_h = d / sqrt 2 = 1264.2: x = 2050 + 1264.2 is clipped to the wall
    outcome, bx, by = sim.kick_ball(1900.0, 1200.0, 45.0, 2000.0, 0.0, 0.3)
    assert outcome == 0
    dv = (2000.0 - 150.0 * math.sqrt(2.0)) / math.sqrt(2.0)
    assert_allclose((bx, by), (sim.X_MAX, 1350.0 - 0.3 * dv))


def test_kick_stops_short_of_the_walls():
    outcome, bx, by = sim.kick_ball(-1000.0, 0.0, 0.0, 2000.0, 0.0, 0.3)
    assert outcome == 0
    assert_allclose((bx, by), (1000.0, 0.0))


def test_kick_goal_and_own_goal_lines():
    assert sim.kick_ball(1500.0, 0.0, 0.0, 2000.0, 0.0, 0.3)[0] == 1
    assert sim.kick_ball(1500.0, 250.0, 0.0, 2000.0, 0.0, 0.3)[0] == 1
    assert sim.kick_ball(1500.0, 310.0, 0.0, 2000.0, 0.0, 0.3)[0] == 0      # beside the mouth
    assert sim.kick_ball(-1500.0, 0.0, 180.0, 2000.0, 0.0, 0.3)[0] == -1
    # KickLeft (phi_after 75) from heading -75 is a kick along +x
    assert sim.kick_ball(1500.0, 0.0, -75.0, 2000.0, 75.0, 0.3)[0] == 1


# ----------------------------------------------------------------------------- walls for robots
def test_walk_is_clipped_at_the_wall():
    assert_allclose(sim.walk(2050.0, 0.0, 0.0, 0.0, 113.0, 0.0), (sim.X_MAX, 0.0, 0.0))
    assert_allclose(sim.walk(0.0, -1300.0, -90.0, 0.0, 113.0, 0.0), (0.0, -1350.0, -90.0),
                    atol=1e-9)


def test_walking_robot_stops_at_the_wall_in_a_trial(teleport5):
    # A at (2050, 0) facing +x sees the ball at (2090, 300) (r 302.7, phi 82.4); Forward
    start = [2050.0, 0.0, 0.0, np.nan, np.nan, np.nan, 2090.0, 300.0]
    trials, traj, _ = run("5d_one", start, teleport5, policy5=uniform5(task.FORWARD),
                          max_decisions=2, record=True)
    assert trials.steps[0] == 2 and trials.reason[0] == sim.CAP
    assert_allclose(traj[0, 1, :3], (sim.X_MAX, 0.0, 0.0))
    assert_allclose(traj[0, 2, :3], (sim.X_MAX, 0.0, 0.0))
    assert np.isnan(traj[0, :, 3:6]).all()


# ----------------------------------------------------------------------------- goals
def test_shot_decision_scores_in_one_step(teleport5):
    # A at (1500, 0) facing the goal with the ball 200 mm ahead; B looks away (phi 166)
    start = [1500.0, 0.0, 0.0, -1500.0, 1000.0, 180.0, 1700.0, 0.0]
    for mode, maps in (("8d", {"actions8": uniform8(STAY_FORWARD_JOINT)}),
                       ("5d_two", {"policy5": uniform5(task.FORWARD)}),
                       ("5d_one", {"policy5": uniform5(task.FORWARD)})):
        t = run(mode, start, teleport5, **maps)
        assert t.success[0] and t.steps[0] == 1 and t.reason[0] == sim.GOAL, mode
    # without (a), the map's Forward walks on instead
    t = run("8d", start, teleport5, actions8=uniform8(STAY_FORWARD_JOINT), shot_decision=False,
            max_decisions=1)
    assert not t.success[0] and t.reason[0] == sim.CAP


def test_final_code_takes_the_best_kick(teleport5):
    start = [1500.0, 0.0, 0.0, -1500.0, 1000.0, 180.0, 1700.0, 0.0]
    t = run("8d", start, teleport5, actions8=uniform8(task.FINAL_CODE), shot_decision=False)
    assert t.success[0] and t.steps[0] == 1
    # KickRight best: from heading 0 it goes to -75 deg, into the side wall
    g = np.zeros((GRID.n_x, GRID.n_y, GRID.n_theta, 3), dtype=np.int64)
    g[..., 1] = 3
    t, traj, _ = run("8d", start, teleport5, actions8=uniform8(task.FINAL_CODE),
                     shot_decision=False, goal_counts=g, max_decisions=1, record=True)
    assert not t.success[0]
    _, bx, by = sim.kick_ball(1500.0, 0.0, 0.0, 2000.0, -75.0, 0.3)
    assert_allclose(traj[0, 1, 6:], (bx, by))
    assert_allclose(by, -1350.0 + 0.3 * (2000.0 - 1350.0 / math.sin(math.radians(75.0)))
                    * math.sin(math.radians(75.0)))


def test_own_goal_fails(teleport5):
    start = [-1500.0, 0.0, 180.0, 1500.0, 1000.0, 0.0, -1700.0, 0.0]
    t = run("8d", start, teleport5, actions8=uniform8(KICK_FORWARD_JOINT), shot_decision=False)
    assert not t.success[0] and t.steps[0] == 1 and t.reason[0] == sim.OWN_GOAL
    # shot decision (a) does not take a kick that does not score: the map's kick follows
    t = run("8d", start, teleport5, actions8=uniform8(KICK_FORWARD_JOINT))
    assert t.reason[0] == sim.OWN_GOAL


def test_kick_without_the_ball_in_the_kick_zone_misses(teleport5):
    start = [1000.0, 0.0, 0.0, -1500.0, 1000.0, 170.0, 1700.0, 0.0]   # ball 700 mm ahead
    t, traj, _ = run("8d", start, teleport5, actions8=uniform8(KICK_FORWARD_JOINT),
                     max_decisions=1, record=True)
    assert t.reason[0] == sim.CAP
    assert_allclose(traj[0, 1], start)


def test_final_kicks_and_their_goals_are_counted(teleport5):
    start = [1500.0, 0.0, 0.0, -1500.0, 1000.0, 180.0, 1700.0, 0.0]
    t = run("8d", start, teleport5, actions8=uniform8(task.FINAL_CODE), shot_decision=False)
    assert t.event("final_kicks")[0] == 1 and t.event("final_goals")[0] == 1
    assert t.event("shots")[0] == 0
    t = run("8d", start, teleport5, actions8=uniform8(task.FINAL_CODE))
    assert t.event("shots")[0] == 1 and t.event("final_kicks")[0] == 0


def test_map_kick_into_a_wall_is_counted_as_a_rebound(teleport5):
    """Eq. 6.17 assumes a kick never meets a wall: Robot2 at (1500, 1000) facing +y with the
    ball 200 mm ahead kicks it 2,000 mm into the side wall (a rebound); from (-1000, 0)
    facing +x the ball stops on the field (no rebound)."""
    for start, rebounds in (([-1500.0, -1000.0, 0.0, 1500.0, 1000.0, 90.0, 1500.0, 1200.0], 1),
                            ([1500.0, -1000.0, 90.0, -1000.0, 0.0, 0.0, -800.0, 0.0], 0)):
        t = run("8d", start, teleport5, actions8=uniform8(KICK_FORWARD_JOINT),
                shot_decision=False, max_decisions=1)
        assert t.event("map_kicks")[0] == 1, start
        assert t.event("map_kick_rebounds")[0] == rebounds and t.event("map_kick_goals")[0] == 0


def test_map_walk_that_loses_the_ball_is_counted(teleport5):
    """Robot2 (B) 160 mm before the ball walks Forward (113 mm): the ball is 47 mm ahead,
    under the 150 mm of Table 6.10's domain: the walk lost the ball (the DP forbids such
    walks where P_ball says so); A's Forward keeps its own view but is Robot1's walk."""
    start = [-1500.0, 0.0, 0.0, 840.0, 0.0, 0.0, 1000.0, 0.0]
    t = run("8d", start, teleport5, actions8=uniform8(FORWARD_FORWARD_JOINT),
            shot_decision=False, max_decisions=1)
    assert t.event("map_walks")[0] == 1 and t.event("map_walks_lost_ball")[0] == 1
    start = [-1500.0, 0.0, 0.0, 500.0, 0.0, 0.0, 1000.0, 0.0]      # 500 mm: still seen
    t = run("8d", start, teleport5, actions8=uniform8(FORWARD_FORWARD_JOINT),
            shot_decision=False, max_decisions=1)
    assert t.event("map_walks")[0] == 1 and t.event("map_walks_lost_ball")[0] == 0


# ----------------------------------------------------------------------------- roles
def state_of(robot1_pose, robot2_pose, ball):
    r, phi = relative_ball(*robot2_pose, *ball)
    return task.continuous_index8(*EDGES, *robot1_pose, *robot2_pose, r, phi)


@pytest.mark.parametrize("a_nearer", [True, False])
def test_nearer_seeing_robot_is_robot2(teleport5, a_nearer):
    """The map kicks only in the cell of (Robot1 = the farther, Robot2 = the nearer robot);
    elsewhere Robot2 walks Forward. A's KickForward scores, B's goes up into the side wall."""
    ball = (1000.0, 0.0)
    a, b = (800.0, 0.0, 0.0), (1000.0, -230.0, 90.0)          # r 200 and 230
    if not a_nearer:
        b = (1000.0, -190.0, 90.0)                            # r 200 and 190
    near, far = (a, b) if a_nearer else (b, a)
    actions8 = uniform8(STAY_FORWARD_JOINT)
    s = state_of(far, near, ball)
    assert s >= 0 and s != state_of(near, far, ball)
    actions8[s] = KICK_FORWARD_JOINT
    t, traj, roles = run("8d", [*a, *b, *ball], teleport5, actions8=actions8,
                         shot_decision=False, max_decisions=1, record=True)
    assert roles[0, 0] == (0 if a_nearer else 1)
    if a_nearer:
        assert t.success[0] and t.steps[0] == 1
    else:
        assert not t.success[0]
        # B kicked up: y = 1350 after 1540 mm, stops 0.3 (2000 - 1540) inside
        assert_allclose(traj[0, 1, 6:], (1000.0, 1350.0 - 0.3 * 460.0), atol=1e-9)
        assert_allclose(traj[0, 1, :6], [*a, *b], atol=1e-9)   # Robot1 (A) stayed


def test_both_kick_in_5d_the_nearer_kicks(teleport5):
    ball = (1000.0, 0.0)
    a = (800.0, 0.0, 0.0)                                     # r 200, its kick scores
    t = run("5d_two", [*a, 1000.0, -230.0, 90.0, *ball], teleport5,
            policy5=uniform5(task.FINAL_CODE), shot_decision=False)
    assert t.success[0] and t.steps[0] == 1
    t, traj, _ = run("5d_two", [*a, 1000.0, -190.0, 90.0, *ball], teleport5,
                     policy5=uniform5(task.FINAL_CODE), shot_decision=False,
                     max_decisions=1, record=True)
    assert not t.success[0]
    assert_allclose(traj[0, 1, 6:], (1000.0, 1350.0 - 0.3 * (2000.0 - 1540.0)), atol=1e-9)


def test_ball_out_code_reads_the_teleported_cell(teleport5):
    start = [0.0, 0.0, 0.0, np.nan, np.nan, np.nan, 500.0, 0.0]   # r 500: interval 1
    s = task.continuous_index5(*EDGES, 0.0, 0.0, 0.0, 500.0, 0.0)
    nph = GRID.shape5[4]
    policy5 = uniform5(task.TURN_LEFT)
    policy5[s] = task.BALL_OUT_CODE
    policy5[s + nph] = task.FORWARD                                # r interval 2
    tele = np.full(GRID.shape5, -1, dtype=np.int8)
    tele.reshape(-1)[s] = 2
    _, traj, _ = run("5d_one", start, tele, policy5=policy5, max_decisions=1, record=True)
    assert_allclose(traj[0, 1, :3], (113.0, 0.0, 0.0))
    _, traj, _ = run("5d_one", start, np.full(GRID.shape5, -1, dtype=np.int8),
                     policy5=policy5, max_decisions=1, record=True)   # no target: Stay
    assert_allclose(traj[0, 1, :3], (0.0, 0.0, 0.0))


def test_ball_out_code_in_8d_reads_robot2s_teleported_cell():
    """A (Robot2, cell (4, 2, 3) with r in interval 1) meets BALL_OUT_CODE; its teleport
    target r interval 2 holds Stay + Forward; every other state turns Robot2 left."""
    a, b = (700.0, 500.0, 100.0), (-1500.0, -1000.0, -90.0)     # B: phi 133, does not see
    ball = ball_field_position(*a, 500.0, 0.0)
    s = state_of(b, a, ball)
    cell5 = task.continuous_index5(*EDGES, *a, 500.0, 0.0)
    assert tuple(np.unravel_index(cell5, GRID.shape5)) == (4, 2, 3, 1, 1)
    nph = GRID.shape5[4]
    actions8 = uniform8(10 * task.STAY + task.TURN_LEFT)
    actions8[s] = task.BALL_OUT_CODE
    actions8[s + nph] = STAY_FORWARD_JOINT
    tele = np.full(GRID.shape5, -1, dtype=np.int8)
    tele[4, 2, 3, 1, 1] = 2
    _, traj, roles = run("8d", [*a, *b, *ball], tele, actions8=actions8, max_decisions=1,
                         record=True)
    assert roles[0, 0] == 0
    t = math.radians(100.0)
    assert_allclose(traj[0, 1, :3], (700.0 + 113.0 * math.cos(t), 500.0 + 113.0 * math.sin(t),
                                     100.0))
    assert_allclose(traj[0, 1, 3:6], b)


# ----------------------------------------------------------------------------- ball search
@pytest.mark.parametrize("mode", ["8d", "5d_two"])
def test_ball_search_turns_a_left_and_b_right(teleport5, mode):
    # ball behind A (phi 180) and at phi 108.4 from B: nobody sees it
    start = [0.0, 0.0, 0.0, 500.0, 500.0, 90.0, -1000.0, 0.0]
    maps = {"actions8": uniform8(0)} if mode == "8d" else {"policy5": uniform5(0)}
    t, traj, roles = run(mode, start, teleport5, max_decisions=1, record=True, **maps)
    # TurnLeft (-15, 5, +28) at heading 0: x + 5, y + 15; TurnRight (20, 5, -32.5) at 90:
    # x + 20, y + 5
    assert_allclose(traj[0, 1, :6], (5.0, 15.0, 28.0, 520.0, 505.0, 57.5), atol=1e-9)
    assert t.reason[0] == sim.LOST_BALL and roles[0, 0] == -1


# ----------------------------------------------------------------------------- reverse states
def reverse_start():
    # ball at the centre, A 300 mm behind it facing it, B 600 mm beyond it facing it
    return [-300.0, 0.0, 0.0, 600.0, 0.0, -180.0, 0.0, 0.0]


def test_reverse_code_without_b_deadlocks_until_the_cap(teleport5):
    t, traj, _ = run("8d", reverse_start(), teleport5, actions8=uniform8(task.REVERSE_CODE),
                     shot_decision=False, reverse_detection=False, max_decisions=5,
                     record=True)
    assert not t.success[0] and t.steps[0] == 5 and t.reason[0] == sim.DEADLOCK
    assert_allclose(traj[0, 5], reverse_start())
    assert t.changes[0] == 0


def test_reverse_code_with_b_in_a_loop_walks_the_seeing_robot_forward(teleport5):
    """Every state reverse (Fig. 6.28's loop): the rule names the nearer robot A, the map
    swaps to B, B's state is reverse too: the thesis's fallback, B (who sees the ball) walks
    Forward: 600 -> 487 -> 374 -> 261. At decisions 2 and 3 the rule renames A (two changes
    in X); at decision 4 B is nearer (261 < 300), the map swaps to A and A walks to -187."""
    t, traj, roles = run("8d", reverse_start(), teleport5,
                         actions8=uniform8(task.REVERSE_CODE), shot_decision=False,
                         reverse_detection=True, max_decisions=4, record=True)
    assert t.reason[0] == sim.CAP and t.steps[0] == 4
    assert_array_equal(roles[0, :4], [1, 1, 1, 0])
    assert t.changes[0] == 2
    assert t.event("map_swaps")[0] == 4 and t.event("fallback_loop")[0] == 4
    assert t.event("fallback_blind")[0] == 0 and t.fallbacks()[0] == 4
    assert_allclose(traj[0, 4, [0, 3]], (-300.0 + 113.0, 600.0 - 3 * 113.0))
    assert_allclose(traj[0, 4, [1, 4]], (0.0, 0.0), atol=1e-9)


def index8(robot1, robot2, ball):
    r, phi = relative_ball(*robot2, *ball)
    return sim.continuous_index8(*EDGES, *robot1, *robot2, r, phi)


def test_reverse_code_swaps_and_acts_from_the_map_when_the_other_robot_sees(teleport5):
    """A (r 300) is named Robot2 by the rule; the map says reverse there; B sees the ball, so
    the names swap and B's state is read: Robot1 (A) Stay, Robot2 (B) Forward, as the
    backup's P_rev average assumed. No fallback, no change in X."""
    start = reverse_start()
    a, b, ball = start[:3], start[3:6], start[6:]
    actions8 = uniform8(STAY_FORWARD_JOINT)
    s_a = index8(b, a, ball)
    actions8[s_a] = task.REVERSE_CODE
    assert actions8[index8(a, b, ball)] == STAY_FORWARD_JOINT
    t, traj, roles = run("8d", start, teleport5, actions8=actions8, shot_decision=False,
                         reverse_detection=True, max_decisions=1, record=True)
    assert roles[0, 0] == 1
    assert_allclose(traj[0, 1, :6], (-300.0, 0.0, 0.0, 487.0, 0.0, -180.0), atol=1e-9)
    assert t.event("map_swaps")[0] == 1 and t.fallbacks()[0] == 0 and t.changes[0] == 0
    assert t.event("map_walks")[0] == 1 and t.event("map_walks_lost_ball")[0] == 0


def test_reverse_code_never_swaps_to_a_robot_blind_to_the_ball(teleport5):
    """B faces away from the ball (phi 180): at a reverse code the names stay, the seeing
    Robot2 A walks Forward and B Stays."""
    start = [-300.0, 0.0, 0.0, 600.0, 0.0, 0.0, 0.0, 0.0]
    assert not task.sees(*relative_ball(*start[3:6], *start[6:]))
    t, traj, roles = run("8d", start, teleport5, actions8=uniform8(task.REVERSE_CODE),
                         shot_decision=False, reverse_detection=True, max_decisions=1,
                         record=True)
    assert roles[0, 0] == 0
    assert_allclose(traj[0, 1, :6], (-187.0, 0.0, 0.0, 600.0, 0.0, 0.0), atol=1e-9)
    assert t.event("fallback_blind")[0] == 1 and t.event("map_swaps")[0] == 0


def test_without_b_names_persist(teleport5):
    """Without (b) names persist while Robot2 sees the ball, even when Robot1 gets nearer."""
    # B (r 280) is Robot2; Robot1 (A, r 300) walks Forward to r 187, B turns left to
    # (275, -15) heading -152: r 275.4, phi -31.1, still seen
    start = [-300.0, 0.0, 0.0, 280.0, 0.0, 180.0, 0.0, 0.0]
    forward_turn = np.uint8(10 * 4 + task.TURN_LEFT)
    for detection, expected in ((False, [1, 1]), (True, [1, 0])):
        t, traj, roles = run("8d", start, teleport5, actions8=uniform8(forward_turn),
                             shot_decision=False, reverse_detection=detection,
                             max_decisions=2, record=True)
        assert_allclose(traj[0, 1, :6], (-187.0, 0.0, 0.0, 275.0, -15.0, -152.0), atol=1e-9)
        assert_array_equal(roles[0, :2], expected)
        assert t.changes[0] == expected.count(0)
    # both walk Forward: A 300 -> 187, B 250 -> 137 (r < 150: does not see) -> A named
    start = [-300.0, 0.0, 0.0, 250.0, 0.0, 180.0, 0.0, 0.0]
    t, traj, roles = run("8d", start, teleport5, actions8=uniform8(FORWARD_FORWARD_JOINT),
                         shot_decision=False, reverse_detection=False, max_decisions=2,
                         record=True)
    assert_array_equal(roles[0, :2], [1, 0])
    assert t.changes[0] == 1


# ----------------------------------------------------------------------------- collisions
@pytest.mark.parametrize("mode, maps", [("8d", {"actions8": uniform8(FORWARD_FORWARD_JOINT)}),
                                        ("5d_two", {"policy5": uniform5(task.FORWARD)})])
def test_collision_ends_the_trial(teleport5, mode, maps):
    # A at 0 and B at 200 face each other, the ball 500 mm to the side: after one Forward
    # each, 113 and 87: 26 mm apart
    start = [0.0, 0.0, 0.0, 200.0, 0.0, 180.0, 100.0, 500.0]
    t = run(mode, start, teleport5, collisions=True, **maps)
    assert not t.success[0] and t.steps[0] == 1 and t.reason[0] == sim.COLLISION
    t = run(mode, start, teleport5, collisions=False, max_decisions=3, **maps)
    assert t.steps[0] == 3 and t.reason[0] != sim.COLLISION


# ----------------------------------------------------------------------------- averaging, threads
def test_common_mean_steps_over_the_starts_all_cases_score():
    a = sim.ScoringTrials(np.array([True, True, False, True]), np.array([10, 20, 30, 40]),
                          np.zeros(4, np.int8), np.zeros(4, np.int64))
    b = sim.ScoringTrials(np.array([True, False, True, True]), np.array([12, 22, 32, 42]),
                          np.zeros(4, np.int8), np.zeros(4, np.int64))
    assert sim.common_mean_steps([a, b]) == [25.0, 27.0]
    assert a.mean_steps == pytest.approx(70.0 / 3.0) and a.success_rate == 0.75
    none = sim.ScoringTrials(np.zeros(4, bool), a.steps, a.reason, a.changes)
    assert all(math.isnan(v) for v in sim.common_mean_steps([a, none]))
    with pytest.raises(ValueError):
        sim.common_mean_steps([a, sim.ScoringTrials(a.success[:2], a.steps[:2], a.reason[:2],
                                                    a.changes[:2])])


def test_random_starts_see_the_ball():
    st = sim.random_starts(300, seed=3)
    assert st.shape == (300, 8)
    assert_array_equal(st, sim.random_starts(300, seed=3))
    assert (np.abs(st[:, [0, 3, 6]]) <= 2100).all() and (np.abs(st[:, [1, 4, 7]]) <= 1350).all()
    for row in st[:20]:
        views = [relative_ball(*row[3 * q:3 * q + 3], *row[6:]) for q in range(2)]
        assert any(task.sees(*v) for v in views)


def test_results_do_not_depend_on_thread_count(teleport5):
    rng = np.random.default_rng(5)
    actions8 = rng.integers(0, task.N_JOINT, GRID.n_states).astype(np.uint8)
    actions8[rng.random(GRID.n_states) < 0.1] = task.REVERSE_CODE
    goals = task.kick_goal_counts(GRID, zeta=10)
    starts = sim.random_starts(400, seed=1)
    out = []
    n_threads = numba.get_num_threads()
    try:
        for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(threads)
            t = sim.run("8d", GRID, starts, actions8=actions8, teleport5=teleport5,
                        goal_counts=goals, reverse_detection=False)
            out.append(t)
    finally:
        numba.set_num_threads(n_threads)
    for name in ("success", "steps", "reason", "changes"):
        assert_array_equal(getattr(out[0], name), getattr(out[1], name))
    assert out[0].steps.max() > 1


# ----------------------------------------------------------------------------- validation
def test_inputs_are_checked(teleport5):
    starts = sim.random_starts(2)
    g = forward_best()
    with pytest.raises(ValueError, match="mode"):
        sim.run("4d", GRID, starts, actions8=uniform8(0), teleport5=teleport5, goal_counts=g)
    with pytest.raises(ValueError, match="entries"):
        sim.run("8d", GRID, starts, actions8=uniform8(0)[:-1], teleport5=teleport5,
                goal_counts=g)
    with pytest.raises(ValueError, match="needs"):
        sim.run("5d_two", GRID, starts, actions8=uniform8(0), teleport5=teleport5,
                goal_counts=g)
    bad = uniform8(0)
    bad[7] = 100
    with pytest.raises(ValueError, match=r"actions8\[7\]"):
        sim.run("8d", GRID, starts, actions8=bad, teleport5=teleport5, goal_counts=g)
    with pytest.raises(ValueError, match="policy5"):
        sim.run("5d_one", GRID, starts, policy5=uniform5(task.REVERSE_CODE),
                teleport5=teleport5, goal_counts=g)
    with pytest.raises(ValueError, match="teleport5"):
        sim.run("8d", GRID, starts, actions8=uniform8(0), teleport5=teleport5[:1],
                goal_counts=g)
    with pytest.raises(ValueError, match="goal_counts"):
        sim.run("8d", GRID, starts, actions8=uniform8(0), teleport5=teleport5,
                goal_counts=g[..., :2])
    with pytest.raises(ValueError, match="starts"):
        sim.run("8d", GRID, starts[:, :7], actions8=uniform8(0), teleport5=teleport5,
                goal_counts=g)
