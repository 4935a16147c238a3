"""The two-robot scoring model (thesis Sec. 6.4): state space, index, actions, tables, final
and virtual states, against the thesis's counts, hand computations and independent
implementations."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.mdp import factored as fm
from vqmdp.tasks import scoring as ts
from vqmdp.tasks.robocup import ball_motion, robot_motion

THESIS = ts.GRIDS["thesis"]
COARSE = ts.GRIDS["coarse"]


# ----------------------------------------------------------------------------- state space
def test_state_count_index_strides_and_map_size():
    assert THESIS.n_states == 610_829_100 == 14**2 * 9**2 * 15**2 * 9 * 19
    assert_array_equal(THESIS.strides8, [43_630_650, 3_116_475, 346_275, 38_475, 2_565, 171,
                                         19, 1])                          # Eq. 6.20
    assert THESIS.size_bits() == 4_275_803_700                            # Eq. 6.19
    assert math.ceil(math.log2(ts.N_SYMBOLS)) == 7 and ts.N_SYMBOLS == 76
    assert THESIS.n_states5 == 323_190
    assert int(np.prod(THESIS.shape_relative)) == 17_660_025


def test_index_and_inverse_and_the_blocking_of_eq_6_21():
    rng = np.random.default_rng(0)
    cells = np.column_stack([rng.integers(0, n, 1000) for n in THESIS.shape8])
    i = ts.state_index(THESIS, cells)
    assert_array_equal(ts.unravel(THESIS, i), cells)
    x1, x2, y1, y2, t1, t2, r, p = cells.T
    assert_array_equal(i // 38_475, 1134 * x1 + 81 * x2 + 9 * y1 + y2)
    assert_array_equal(i % 38_475, 2565 * t1 + 171 * t2 + 19 * r + p)
    assert ts.state_index(THESIS, [13, 13, 8, 8, 14, 14, 8, 18]) == THESIS.n_states - 1
    with pytest.raises(ValueError):
        ts.state_index(THESIS, [14, 0, 0, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError):
        ts.unravel(THESIS, THESIS.n_states)


def test_continuous_index_matches_the_cell_index():
    e = THESIS.edges5()
    # Robot1 at (-1950, 1000, 10 deg), Robot2 at (1000, -1300, -170 deg), ball at 200 mm, 0 deg
    s = ts.continuous_index8(*e, -1950.0, 1000.0, 10.0, 1000.0, -1300.0, -170.0, 200.0, 0.0)
    cell = [0, 10, 7, 0, 7, 0, 0, 9]
    assert s == ts.state_index(THESIS, cell)
    assert ts.continuous_index8(*e, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3200.0, 0.0) == -1
    assert ts.continuous_index5(*e, 1000.0, -1300.0, 190.0, 200.0, 0.0) == (
        ((10 * 9 + 0) * 15 + 0) * 9 + 0) * 19 + 9


def test_actions_of_table_6_11_and_the_joint_numbering():
    assert ts.N_JOINT == 73 == 7 * 10 + 3
    assert ts.ROBOT1_ACTIONS.names == ("Stay", "Backward", "RightSide", "LeftSide", "Forward",
                                       "TurnRight", "TurnLeft")
    assert ts.ROBOT2_ACTIONS.n_actions == 13
    assert_array_equal(ts.ROBOT2_ACTIONS.is_kick, [False] * 10 + [True] * 3)
    assert_array_equal(ts.ROBOT2_ACTIONS.kick_targets[10:], [[2000, 0], [2000, -75], [2000, 75]])
    names = ts.joint_action_names()
    assert names[0] == "Stay+Forward" and names[13] == "Backward+ShortForward"
    assert names[70:] == ["Stay+KickForward", "Stay+KickRight", "Stay+KickLeft"]
    assert_array_equal(ts.JOINT_ACTIONS[:70, 0] * 10 + ts.JOINT_ACTIONS[:70, 1], np.arange(70))
    # both robots' Forward, TurnRight and TurnLeft are the same walks
    for n in ("Forward", "TurnRight", "TurnLeft"):
        assert_array_equal(ts.ROBOT1_ACTIONS.displacements[ts.ROBOT1_ACTIONS.index(n)],
                           ts.ROBOT2_ACTIONS.displacements[ts.ROBOT2_ACTIONS.index(n)])


def test_kick_zone_and_kick_cells():
    zone = THESIS.kick_zone()
    assert zone.sum() == 7 and zone[0, 6:13].all()                     # [r]_0 x [phi]_6..12
    # states where Robot2 always kicks (NOTES.md: 25,004,700)
    assert zone.sum() * 14**2 * 9**2 * 15**2 == 25_004_700
    assert_array_equal(ts.kick_table(THESIS), [[7, 9], [7, 2], [7, 17]])  # r = 2000 in [1850, 2450)
    assert COARSE.kick_zone().sum() == 1


# ----------------------------------------------------------------------------- goals
@pytest.mark.parametrize("start, end, expected", [
    ((1000.0, 0.0), (3000.0, 0.0), 1),            # straight into the sky-blue goal
    ((1000.0, 0.0), (2000.0, 0.0), 0),            # stops short
    ((1000.0, 500.0), (3000.0, 500.0), 0),        # beside the mouth
    ((1000.0, 0.0), (-3000.0, 0.0), -1),          # own goal
    ((1800.0, 1000.0), (2400.0, -1000.0), 1),     # x = 2100 at t = 0.5, y = 0
])
def test_path_scores_by_hand(start, end, expected):
    assert ts.path_scores(*start, *end) == expected


def test_path_that_meets_a_side_wall_first_does_not_score():
    # from (1500, 1200) heading to (2500, 1700): y = 1350 at t = 0.3, before x = 2100 (t = 0.6)
    assert ts.path_scores(1500.0, 1200.0, 2500.0, 1700.0) == 0


def test_final_cells_against_an_independent_count():
    zeta = 400
    counts = ts.kick_goal_counts(THESIS, zeta, seed=3)
    rng = np.random.default_rng(5)
    ex, ey, et, _, _ = THESIS.edges5()
    for i, j, k in [(13, 4, 7), (12, 4, 7), (13, 3, 6), (11, 5, 8), (13, 4, 11)]:
        x = rng.uniform(ex[i], ex[i + 1], 20_000)
        y = rng.uniform(ey[j], ey[j + 1], 20_000)
        t = rng.uniform(et[k], et[k + 1], 20_000)
        for kick, (r_after, phi_after) in enumerate(ts.ROBOT2_ACTIONS.kick_targets[10:]):
            a = np.radians(t + phi_after)
            dx, dy = r_after * np.cos(a), r_after * np.sin(a)
            with np.errstate(divide="ignore", invalid="ignore"):
                tx = np.where(dx > 0, (2100 - x) / dx, np.inf)
                ty = np.where(dy > 0, (1350 - y) / dy, np.where(dy < 0, (-1350 - y) / dy, np.inf))
            goal = (tx <= 1) & (tx < ty) & (np.abs(y + tx * dy) < 300)
            p = goal.mean()
            sd = math.sqrt(max(p * (1 - p), 1e-4) / zeta)
            assert abs(counts[i, j, k, kick] / zeta - p) < 5 * sd + 0.01, (i, j, k, kick)


# ----------------------------------------------------------------------------- ball out
def test_ball_out_count_is_the_thesis_s():
    out = ts.ball_out_cells(THESIS)
    assert out.sum() == 62_851
    assert out.sum() * 14 * 9 * 15 == 118_788_390                        # Sec. 6.4.4


def test_ball_out_corner_test_by_brute_force_on_some_cells():
    out = ts.ball_out_cells(THESIS)
    ex, ey, et, er, ep = THESIS.edges5()
    rng = np.random.default_rng(1)
    for _ in range(300):
        c = [rng.integers(0, n) for n in THESIS.shape5]
        corners = np.array(np.meshgrid(*[[e[q], e[q + 1]] for e, q in zip((ex, ey, et, er, ep), c)],
                                       indexing="ij")).reshape(5, -1)
        x, y, t, r, p = corners
        bx, by = x + r * np.cos(np.radians(t + p)), y + r * np.sin(np.radians(t + p))
        outside = (np.abs(bx) > 2100) | (np.abs(by) > 1350)
        assert out[tuple(c)] == outside.all()


def test_teleport_goes_to_the_outermost_inner_interval_inside():
    out = ts.ball_out_cells(THESIS)
    target = ts.teleport_targets(out)
    assert_array_equal(target >= 0, out)
    i, j, k, h, l = np.nonzero(out)
    t = target[i, j, k, h, l]
    assert np.all(t < h) and not out[i, j, k, t, l].any()
    # every interval between the target and the ball-out one is ball-out too
    for n in range(0, i.size, 997):
        assert out[i[n], j[n], k[n], t[n] + 1:h[n] + 1, l[n]].all()
    assert not out[:, :, :, 0, :].any()    # the ball just ahead of a robot is never out


# ----------------------------------------------------------------------------- factor tables
def _cell(edges, v):
    return np.searchsorted(edges, v, side="right") - 1


def test_factor_tables_equal_a_brute_force_monte_carlo_of_the_8d_move():
    """Sample continuous two-robot states of one coarse cell, move both robots by a joint
    walk, and compare each factor's outcome frequencies with P_robot and P_ball."""
    samples = 40_000
    robot = ts.robot_table(COARSE, samples=samples, cutoff=0.0, seed=0)
    ball = ts.ball_table(COARSE, samples=samples, cutoff=0.0, seed=1)
    ex, ey, et, er, ep = COARSE.edges5()
    rng = np.random.default_rng(7)
    nt, nph = COARSE.n_theta, COARSE.shape5[4]
    for a in (5, 24, 68):                     # joint walks
        a1, a2 = ts.JOINT_ACTIONS[a]
        d1, d2 = ts.ROBOT1_ACTIONS.displacements[a1], ts.ROBOT2_ACTIONS.displacements[a2]
        cell = (1, 4, 0, 2, 2, 3, 1, 1)       # x1, x2, y1, y2, theta1, theta2, r, phi
        x1 = rng.uniform(ex[cell[0]], ex[cell[0] + 1], samples)
        x2 = rng.uniform(ex[cell[1]], ex[cell[1] + 1], samples)
        y1 = rng.uniform(ey[cell[2]], ey[cell[2] + 1], samples)
        y2 = rng.uniform(ey[cell[3]], ey[cell[3] + 1], samples)
        t1 = rng.uniform(et[cell[4]], et[cell[4] + 1], samples)
        t2 = rng.uniform(et[cell[5]], et[cell[5] + 1], samples)
        r = rng.uniform(er[cell[6]], er[cell[6] + 1], samples)
        p = rng.uniform(ep[cell[7]], ep[cell[7] + 1], samples)
        for who, (x, y, t, d, k) in enumerate([(x1, y1, t1, d1, cell[4]),
                                              (x2, y2, t2, d2, cell[5])]):
            moved = np.array([robot_motion(*v, *d) for v in zip(x, y, t)])
            i0 = cell[0] if who == 0 else cell[1]
            j0 = cell[2] if who == 0 else cell[3]
            key = (_cell(ex, moved[:, 0]) - i0, _cell(ey, moved[:, 1]) - j0,
                   _cell(et, moved[:, 2]))
            w = ts.WALKS.index(ts.ROBOT1_ACTIONS.names[a1] if who == 0
                               else ts.ROBOT2_ACTIONS.names[a2])
            ptr, di, dj, kk, pr = robot
            lo, hi = ptr[w * nt + k], ptr[w * nt + k + 1]
            for n in range(lo, hi):
                f = np.mean((key[0] == di[n]) & (key[1] == dj[n]) & (key[2] == kk[n]))
                sd = math.sqrt(max(pr[n] * (1 - pr[n]), 1e-4) / samples)
                assert abs(f - pr[n]) < 6 * sd, (a, who, n)
        moved = np.array([ball_motion(*v, *d2) for v in zip(r, p)])
        h2, l2 = _cell(er, moved[:, 0]), _cell(ep, moved[:, 1])
        outside = (moved[:, 0] < er[0]) | (moved[:, 0] >= er[-1]) | (moved[:, 1] < ep[0]) | (
            moved[:, 1] >= ep[-1])
        bptr, bh, bl, bp = ball
        key = (a2 * COARSE.shape5[3] + cell[6]) * nph + cell[7]
        for n in range(bptr[key], bptr[key + 1]):
            f = np.mean(outside) if bh[n] == fm.OUT else np.mean(
                ~outside & (h2 == bh[n]) & (l2 == bl[n]))
            sd = math.sqrt(max(bp[n] * (1 - bp[n]), 1e-4) / samples)
            assert abs(f - bp[n]) < 6 * sd, (a, n)


def test_robot2_tables_kick_only_in_the_zone_and_walk_only_outside():
    robot = ts.robot_table(COARSE, 2000, 0.01, 0)
    ball = ts.ball_table(COARSE, 2000, 0.01, 1)
    t = ts.robot2_factor_tables(COARSE, robot, ball)
    allowed_rows = np.diff(t.ball_ptr).reshape(13, *COARSE.shape5[3:]) > 0
    zone = COARSE.kick_zone()
    assert not allowed_rows[:10, zone].any() and allowed_rows[10:, zone].all()
    assert not allowed_rows[10:, ~zone].any()
    assert not t.ball_allowed()[:10, zone].any()
    # a kick: pose unchanged, the ball to the P_kick cell
    nt = COARSE.n_theta
    for k in range(nt):
        n = t.robot_ptr[11 * nt + k]
        assert (t.robot_di[n], t.robot_dj[n], t.robot_k[n], t.robot_p[n]) == (0, 0, k, 1.0)
    key = (12 * COARSE.shape5[3] + 0) * COARSE.shape5[4] + 1
    n = t.ball_ptr[key]
    assert (t.ball_h[n], t.ball_l[n]) == tuple(ts.kick_table(COARSE)[2])


# ----------------------------------------------------------------------------- reverse states
def _reverse_brute_force(grid, config, test):
    """The 144-sample rule of tasks.scoring for reverse test ``test``, written out with
    numpy: (reverse, P_rev histogram, samples where Robot1 sees the ball)."""
    ex, ey, et, er, ep = grid.edges5()
    ii, jj, k1, k2, h, l = config
    di, dj = ii - (grid.n_x - 1), jj - (grid.n_y - 1)
    w = ex[1] - ex[0], ey[1] - ey[0]
    rows, r1s, r2s, swaps = {}, [], [], 0
    for dx in w[0] * (di + np.array([-1, 0, 1])):
        for dy in w[1] * (dj + np.array([-1, 0, 1])):
            for t2 in et[k2:k2 + 2]:
                for r in er[h:h + 2]:
                    for p in ep[l:l + 2]:
                        for t1 in et[k1:k1 + 2]:
                            bx = r * np.cos(np.radians(t2 + p)) - dx
                            by = r * np.sin(np.radians(t2 + p)) - dy
                            r1 = math.hypot(bx, by)
                            p1 = (math.degrees(math.atan2(by, bx)) - t1 + 180) % 360 - 180
                            if 150 <= r1 < 3150 and -95 <= p1 < 95:
                                r1s.append(r1)
                                r2s.append(r)
                                swaps += r1 < r
                                if test == "swap_majority" and not r1 < r:
                                    continue
                                c = _cell(er, r1) * (ep.size - 1) + _cell(ep, p1)
                                rows[c] = rows.get(c, 0) + 1
    nearer = bool(r1s) and np.mean(r1s) < np.mean(r2s)
    reverse = {"literal": nearer, "seen_majority": nearer and 2 * len(r1s) > 144,
               "swap_majority": 2 * swaps > 144}[test]
    return reverse, rows, len(r1s)


@pytest.mark.parametrize("test", ts.REVERSE_TESTS)
def test_reverse_table_equals_a_written_out_sampling(test):
    table = ts.reverse_table(COARSE, test)
    shape = COARSE.shape_relative
    assert table.reverse.size == int(np.prod(shape))
    rng = np.random.default_rng(2)
    picks = list(rng.integers(0, table.reverse.size, 80))
    if table.reverse.any():
        picks += list(rng.choice(np.flatnonzero(table.reverse), 60))
    for c in picks:
        reverse, rows, _ = _reverse_brute_force(COARSE, np.unravel_index(c, shape), test)
        assert table.reverse[c] == reverse, c
        got = dict(zip(table.cell[table.ptr[c]:table.ptr[c + 1]].tolist(),
                       table.count[table.ptr[c]:table.ptr[c + 1]].tolist()))
        assert got == (rows if reverse else {})
        if reverse:
            assert table.total[c] == sum(rows.values())
    p = table.probabilities()
    key = np.repeat(np.arange(table.total.size), np.diff(table.ptr))
    assert_allclose(np.bincount(key, p, table.total.size)[table.reverse], 1.0)


@pytest.mark.slow
def test_reverse_tests_on_the_between_grid_against_the_written_out_sampling():
    """The readings on the grid between (600 x 540 mm cells): the literal test takes
    configurations where Robot1 sees the ball in under half of the samples, the majority
    readings never do; random configurations against the written-out sampling."""
    grid = ts.GRIDS["between"]
    shape = grid.shape_relative
    counts = {t: ts.reverse_test_counts(grid, t) for t in ts.REVERSE_TESTS}
    lit, seen, swap = (counts[t]["reverse_configurations"] for t in ts.REVERSE_TESTS)
    assert lit > seen > swap > 0
    assert counts["literal"]["robot1_sees_in_under_half"] > 0
    assert counts["seen_majority"]["robot1_sees_in_under_half"] == 0
    assert counts["swap_majority"]["robot1_sees_in_under_half"] == 0
    rng = np.random.default_rng(5)
    for c in rng.integers(0, int(np.prod(shape)), 400):
        got = {t: _reverse_brute_force(grid, np.unravel_index(c, shape), t)
               for t in ts.REVERSE_TESTS}
        assert got["seen_majority"][0] == (got["literal"][0] and 2 * got["literal"][2] > 144)


# Robot1 one x cell (700 mm) ahead of Robot2 on the coarse grid, Robot2 facing +x
# (theta2 cell [-36, 36)) with the ball 950-3150 mm away (r cell 2)
PART_OF_THE_CELL = (COARSE.n_x, COARSE.n_y - 1, 0, 2, 2, 1)   # Robot1 faces -x, phi ahead
MOST_OF_THE_CELL = (COARSE.n_x, COARSE.n_y - 1, 1, 2, 2, 0)   # Robot1 -108..-36, phi right


@pytest.mark.parametrize("config, n_seen, expected", [
    # Robot1 sees the ball in 49 of the 144 samples and is nearer on average there: the
    # literal test calls it reverse (a swap the robots can make in a third of the cell)
    (PART_OF_THE_CELL, 49, {"literal": True, "seen_majority": False, "swap_majority": False}),
    # in 80 of 144, nearer on average, but the per-sample rule swaps in fewer than 73
    (MOST_OF_THE_CELL, 80, {"literal": True, "seen_majority": True, "swap_majority": False})])
def test_reverse_test_robot1_seeing_the_ball_in_part_of_the_cell(config, n_seen, expected):
    c = np.ravel_multi_index(config, COARSE.shape_relative)
    for test, want in expected.items():
        reverse, rows, seen = _reverse_brute_force(COARSE, config, test)
        assert seen == n_seen and reverse == want, test
        table = ts.reverse_table(COARSE, test)
        assert table.reverse[c] == want, test
        if want:   # P_rev over the samples Robot1 sees the ball in
            assert table.total[c] == n_seen == sum(rows.values())


def test_a_robot1_standing_by_the_ball_makes_the_state_reverse():
    table = ts.reverse_table(COARSE, "literal")
    ii, jj = COARSE.n_x - 1 + 1, COARSE.n_y - 1   # Robot1 one x cell ahead of Robot2
    # Robot2 faces +x (theta2 cell [-36, 36)), sees the ball far ahead; Robot1 faces -x
    c = np.ravel_multi_index((ii, jj, 0, 2, 2, 1), COARSE.shape_relative)
    assert table.reverse[c]
    c = np.ravel_multi_index((ii - 2, jj, 2, 2, 0, 1), COARSE.shape_relative)  # Robot1 behind
    assert not table.reverse[c]


def test_kinds_counted_over_every_state_by_precedence():
    out5 = ts.ball_out_cells(COARSE).ravel()
    final5 = ts.final_mask5(COARSE, ts.final_pose_cells(ts.kick_goal_counts(COARSE, 100, 2), 100))
    table = ts.reverse_table(COARSE, "literal")
    kinds = ts.count_kinds(COARSE, final5, out5, table.reverse)
    cells = ts.unravel(COARSE, np.arange(COARSE.n_states))
    x1, x2, y1, y2, t1, t2, r, p = cells.T
    s5 = np.ravel_multi_index((x2, y2, t2, r, p), COARSE.shape5)
    c = np.ravel_multi_index((x1 - x2 + COARSE.n_x - 1, y1 - y2 + COARSE.n_y - 1, t1, t2, r, p),
                             COARSE.shape_relative)
    final, out, rev = final5[s5], out5[s5] & ~final5[s5], table.reverse[c] & ~out5[s5] & ~final5[s5]
    assert kinds == {"ordinary": int((~final & ~out & ~rev).sum()), "final": int(final.sum()),
                     "ball_out": int(out.sum()), "reverse": int(rev.sum())}
    assert ts.reverse_state_count(COARSE, table.reverse) == int(table.reverse[c].sum())
    assert kinds["final"] > 0 and kinds["ball_out"] > 0 and kinds["reverse"] > 0


def test_grid_checks_name_the_field():
    with pytest.raises(ValueError, match="r_edges"):
        ts.ScoringGrid(r_edges=(100.0, 3150.0))
    with pytest.raises(ValueError, match="phi_edges"):
        ts.ScoringGrid(phi_edges=(-95.0, 95.0, 90.0))
    with pytest.raises(ValueError, match="kick zone"):
        ts.ScoringGrid(r_edges=(150.0, 3150.0))
    with pytest.raises(ValueError, match="scoring grid"):
        ts.grid_from("fine")
    assert ts.ScoringGrid.from_dict(THESIS.to_dict()) == THESIS
