"""Going to ball (Sec. 6.2): motion model, state index, final states, factored operator."""
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.tasks import ball as b
from vqmdp.tasks import robocup
from vqmdp.mdp import factored as bd

COARSE = b.GRIDS["coarse"]


@pytest.fixture(scope="module")
def coarse_tables():
    return b.factor_tables(COARSE, robot_samples=4000, ball_samples=2000, seed=3)


def test_thesis_grid_sizes_and_index():
    g = b.GRIDS["thesis"]
    assert g.n_states == 765_450
    assert_allclose(np.diff(g.r_edges), [100, 100, 100, 200, 300, 400, 500, 600, 700])
    # Eq. 6.1 strides
    assert_array_equal(g.grid.strides, [36450, 2430, 135, 15, 1])
    edges = g.edges()
    # Table 6.1(c): i_r = floor(3/2 + sqrt(2r - 675) / 10) for r >= 450
    for r in (450.0, 649.9, 650.0, 1000.0, 2449.0, 3149.9):
        want = int(np.floor(1.5 + np.sqrt(2 * r - 675) / 10))
        assert b.state_index(*edges, -2100.0, -1350.0, -180.0, r, -75.0) == want * 15
    x, y, th, r, ph = 150.0, -100.0, 35.0, 300.0, 12.0
    want = (36450 * ((x + 2100) // 200) + 2430 * ((y + 1350) // 180)
            + 135 * ((th + 180) // 20) + 15 * ((r - 150) // 100) + (ph + 75) // 10)
    assert b.state_index(*edges, x, y, th, r, ph) == want
    assert b.state_index(*edges, 2100.0, 0.0, 0.0, 300.0, 0.0) == -1
    assert b.state_index(*edges, 0.0, 0.0, 0.0, 3150.0, 0.0) == -1
    assert b.state_index(*edges, 0.0, 0.0, 0.0, 300.0, 75.0) == -1
    assert b.state_index(*edges, 0.0, 0.0, 180.0, 300.0, 0.0) == b.state_index(
        *edges, 0.0, 0.0, -180.0, 300.0, 0.0)


def test_final_state_counts():
    # union as printed: 11,060; intersection reading: 8,274 (NOTES.md); thesis 8,175
    assert b.terminal_mask(b.BallGrid(final_rule="union")).sum() == 11_060
    assert b.terminal_mask(b.BallGrid(final_rule="intersection")).sum() == 8_274
    t = b.terminal_mask(b.GRIDS["thesis"]).reshape(b.GRIDS["thesis"].shape)
    # only [r]_0 and [phi]_4..10; [theta]_7..10 everywhere on the field
    assert not t[:, :, :, 1:].any()
    assert not t[..., :4].any() and not t[..., 11:].any()
    assert t[:, :, 7:11, 0, 4:11].all()
    # S_robot_f2: at [x]_0 any theta in [theta]_3..14 is final
    assert t[0, :, 3:15, 0, 4:11].all()
    # the goal behind the robot (theta = 180 in the field's middle) is not final
    assert not t[10, 7, 0, 0].any()


@pytest.mark.parametrize("a", range(len(b.ACTIONS)))
def test_motion_is_rigid(a):
    rng = np.random.default_rng(a)
    n = 200
    state = np.column_stack([rng.uniform(-2000, 2000, n), rng.uniform(-1300, 1300, n),
                             rng.uniform(-180, 180, n), rng.uniform(150, 3150, n),
                             rng.uniform(-75, 75, n)])
    after = b.step(state, a)
    # the ball's field position does not move
    before_ball = np.array([robocup.ball_field_position(*s) for s in state])
    after_ball = np.array([robocup.ball_field_position(*s) for s in after])
    assert_allclose(after_ball, before_ball, atol=1e-8)
    # distance moved equals the displacement's length; composing with the inverse move
    dx, dy, dth = b.DISPLACEMENTS[a]
    assert_allclose(np.hypot(after[:, 0] - state[:, 0], after[:, 1] - state[:, 1]),
                    np.hypot(dx, dy), atol=1e-9)
    back = np.empty_like(after)
    for m in range(n):
        # inverse: turn back, then move by -(dx, dy) in the original frame
        x, y, th = after[m, :3]
        th0 = th - dth
        t0 = np.radians(th0)
        back[m, 0] = x - (dx * np.sin(t0) + dy * np.cos(t0))
        back[m, 1] = y - (-dx * np.cos(t0) + dy * np.sin(t0))
        back[m, 2] = (th0 + 180) % 360 - 180
    assert_allclose(back[:, :2], state[:, :2], atol=1e-8)
    assert_allclose(np.cos(np.radians(back[:, 2] - state[:, 2])), 1.0, atol=1e-12)


def test_forward_and_turn_directions():
    # facing +x (theta = 0), Forward moves +x; RightSide moves -y (to the robot's right)
    s = np.array([0.0, 0.0, 0.0, 1000.0, 0.0])
    f = b.step(s, 0)
    assert_allclose(f[:3], [113.0, 0.0, 0.0], atol=1e-9)
    assert_allclose(f[3:], [887.0, 0.0], atol=1e-9)
    side = b.step(s, 5)
    assert side[1] == pytest.approx(-114.0) and side[2] == pytest.approx(5.0)
    # a ball dead ahead appears to the left after a step to the right
    assert side[4] > 0
    # TurnLeft turns counter-clockwise: the ball ahead moves to the right (phi < 0)
    assert b.step(s, 2)[4] < 0


def test_tables_probabilities_and_thesis_rows():
    g = b.GRIDS["thesis"]
    robot = b.robot_table(g, samples=20_000)
    ptr, di, dj, kk, p = robot
    assert ptr.size == 38 * 18 + 1
    sums = np.add.reduceat(p, ptr[:-1])
    assert_allclose(sums, 1.0, atol=1e-12)
    assert p.min() >= 0.01
    # a_0 (Forward 113 mm) facing theta in [-180, -160): the robot moves towards -x, so
    # Delta i is -1 or 0, and theta stays in its interval
    rows = slice(ptr[0], ptr[1])
    assert set(di[rows]) <= {-1, 0} and set(kk[rows]) == {0}
    # closed form: a point uniform in the cell moves by (dx, dy) = 113 (cos t, sin t), so
    # P(Delta i = -1) = |dx| / 200 and P(Delta j = -1) = |dy| / 180, independent given t
    t = np.radians(np.linspace(-180, -160, 20_001))
    px, py = 113 * np.abs(np.cos(t)) / 200, 113 * np.abs(np.sin(t)) / 180
    want = [np.mean(px * py), np.mean(px * (1 - py)), np.mean((1 - px) * py),
            np.mean((1 - px) * (1 - py))]
    got = {(int(i), int(j)): q for i, j, q in zip(di[rows], dj[rows], p[rows])}
    # (the thesis prints 6, 52, 4 and 38 % for these rows; the closed form gives 6, 49, 5, 40)
    assert_allclose([got[(-1, -1)], got[(-1, 0)], got[(0, -1)], got[(0, 0)]], want, atol=0.01)
    # the thesis's 3,741 rows from 10^5 samples; 3,715 from ours at 2 * 10^4 is within 2 %
    assert abs(ptr[-1] - 3741) / 3741 < 0.02


def _explicit_rows(op, s, a):
    """Action a's materialised rows in state s: (no successor outside S, [(s', P)])."""
    t = op.tables
    nx, ny, nt, nr, nph = op.shape
    i, j, k, h, l = np.unravel_index(s, op.shape)
    ok, rows = True, []
    bk = (a * nr + h) * nph + l
    for rr in range(t.robot_ptr[a * nt + k], t.robot_ptr[a * nt + k + 1]):
        i2, j2 = i + t.robot_di[rr], j + t.robot_dj[rr]
        ok &= 0 <= i2 < nx and 0 <= j2 < ny
        for bb in range(t.ball_ptr[bk], t.ball_ptr[bk + 1]):
            if t.ball_h[bb] < 0:
                ok = False
            elif ok:
                rows.append((np.ravel_multi_index((i2, j2, t.robot_k[rr], t.ball_h[bb],
                                                   t.ball_l[bb]), op.shape),
                             t.robot_p[rr] * t.ball_p[bb]))
    return ok, rows


def _explicit_q(op, C, s):
    """One state's backups from its materialised rows; inf where a successor is outside S."""
    Q = np.full(op.n_actions, np.inf)
    for a in range(op.n_actions):
        ok, rows = _explicit_rows(op, s, a)
        if ok:
            Q[a] = 100 + sum(p * C[s2] for s2, p in rows)
    return Q


def test_factored_operator_equals_materialised():
    tiny = b.BallGrid(n_x=5, n_y=4, n_theta=6, r_edges=(150.0, 450.0, 1350.0, 3150.0), n_phi=5)
    op = bd.FactoredMDP(b.factor_tables(tiny, 3000, 2000, seed=5), b.terminal_mask(tiny))
    assert op.terminal.any()
    rng = np.random.default_rng(0)
    C = rng.integers(0, 5000, op.n_states).astype(np.uint16)
    C[op.terminal] = 0
    want = np.array([_explicit_q(op, C.astype(np.float64), s) for s in range(op.n_states)])
    want[op.terminal] = 0.0
    got = bd.q_costs(op, C) / bd.COST_UNIT
    finite = np.isfinite(want)
    assert_array_equal(np.isfinite(got), finite)
    assert finite.any() and (~finite).any()
    assert_allclose(got[finite], want[finite], rtol=1e-5)
    # one sweep in the colour order equals serial Gauss-Seidel in that order on the explicit
    # operator
    C1 = C.copy()
    bd.sweep(op, C1)
    C2 = C.astype(np.float64)
    order = np.concatenate([np.flatnonzero(np.unravel_index(np.arange(op.n_states),
                                                            op.shape)[0] % op.colours == c)
                            for c in range(op.colours)])
    for s in order:
        if op.terminal[s]:
            continue
        q = _explicit_q(op, C2, s).min()
        C2[s] = bd.SATURATED if not np.isfinite(q) else min(bd.SATURATED, np.floor(q + 0.5))
    assert_array_equal(C1, C2.astype(np.uint16))


@pytest.fixture(scope="module")
def solved(coarse_tables):
    """Value iteration of the coarse grid from each start, on an operator of its own: the
    operator as its run left it (the ascending sweeps' bounds, the blocks' stamps) and the
    result. Shared by the tests below, which compare it with sweeps written out."""
    out = {}
    for initial in bd.INITIAL_VALUES:
        op = bd.FactoredMDP(coarse_tables, b.terminal_mask(COARSE))
        out[initial] = op, bd.value_iteration(op, initial)
    return out


def test_value_iteration_fixed_point(coarse_tables, solved):
    for initial in bd.INITIAL_VALUES:
        _, res = solved[initial]
        op = bd.FactoredMDP(coarse_tables, b.terminal_mask(COARSE))
        assert res.converged and res.deltas[-1] == 0
        C = res.costs.copy()
        assert bd.sweep(op, C) == 0  # a fixed point of the rounded operator
        Q = bd.q_costs(op, res.costs)
        best = Q.min(axis=1)
        live = ~op.terminal & np.isfinite(best)
        assert_allclose(res.costs[live] * bd.COST_UNIT,
                        np.minimum(best[live], 655.35), atol=0.005 + 1e-6)
        assert (res.costs[op.terminal] == 0).all()
        assert (res.costs[~np.isfinite(best) & ~op.terminal] == bd.SATURATED).all()


def test_skipping_settled_blocks_is_exact(solved):
    """Value iteration that skips robot blocks whose successors did not change equals full
    sweeps, sweep for sweep."""
    op, res = solved["saturated"]
    C = bd.initial_costs(op, "saturated")
    deltas = []
    while not deltas or deltas[-1] > 0:
        deltas.append(bd.sweep(op, C, continuing=False))
    assert_array_equal(C, res.costs)
    assert_allclose(deltas, res.deltas)
    assert op.eval_stamp.max() >= 0


def test_ascending_sweeps_equal_plain_sweeps(coarse_tables, solved):
    """From V = 0 the ascending sweeps (action-cost bounds, values only raised) give the costs
    of plain Gauss-Seidel sweeps sweep for sweep; from any start below the least fixed point
    they end on it."""
    op, res = solved["zero"]
    assert op.q_bound is not None and np.isfinite(op.q_bound).any()
    C = bd.initial_costs(op, "zero")
    plain = []
    while not plain or plain[-1] > 0:
        plain.append(bd.sweep(op, C, continuing=len(plain) > 0))
    assert_array_equal(C, res.costs)
    assert_allclose(plain, res.deltas)
    assert len(plain) > 50  # long enough that stale bounds would have shown
    rng = np.random.default_rng(1)
    below = (res.costs * rng.uniform(0.0, 1.0, op.n_states)).astype(np.uint16)
    warm = bd.value_iteration(bd.FactoredMDP(coarse_tables, op.terminal), "zero", C0=below)
    assert warm.converged and len(warm.deltas) < len(res.deltas)
    assert_array_equal(warm.costs, res.costs)


def test_action_tables_share_one_format():
    """Table 6.2's walks and Table 6.11's walks and kicks in the one ActionTable format."""
    walks = [("Stay", 0.0, 0.0, 0.0), ("Forward", 0.0, 113.0, 0.0)]
    kicks = [("KickForward", 2000.0, 0.0), ("KickRight", 2000.0, -75.0)]
    table = robocup.ActionTable.from_rows(walks, kicks)
    assert table.names == ("Stay", "Forward", "KickForward", "KickRight")
    assert_array_equal(table.is_kick, [False, False, True, True])
    assert_array_equal(table.displacements[3], [0.0, 0.0, 0.0])      # a kick leaves the pose
    assert_array_equal(table.kick_targets[3], [2000.0, -75.0])
    sub = table.subset(["KickRight", "Forward"])
    assert_array_equal(sub.displacements, [[0, 0, 0], [0, 113, 0]])
    assert sub.index("Forward") == 1 and not b.ACTION_TABLE.is_kick.any()
    assert b.ACTION_TABLE.n_actions == 38 and b.ACTION_TABLE.index("TurnLeft") == 2
    with pytest.raises(ValueError, match="distinct"):
        robocup.ActionTable.from_rows(walks + [("Stay", 1.0, 0.0, 0.0)])


def test_walls_cut_the_corners_and_open_the_goals():
    x = np.array([0.0, 2100.0, 2000.0, 1900.0, 2250.0, 2250.0, 2401.0, -2250.0])
    y = np.array([0.0, 1350.0, 1200.0, 1200.0, 299.0, 301.0, 0.0, -100.0])
    # centre; corner point; 250 mm from the corner (behind the wall, legs 300 mm); 350 mm
    # from it; inside the sky-blue goal; beside it; behind its back wall; the yellow goal
    assert_array_equal(robocup.inside_walls(x, y),
                       [True, False, False, True, True, False, False, True])


# ----------------------------------------------------------------------------- ball off the field
def _corners_off(grid, s):
    """Brute force: the ball off the field at all 32 corners of cell s."""
    ix = np.unravel_index(s, grid.shape)
    edges = grid.edges()
    out = True
    for corner in np.ndindex(*(2,) * 5):
        x, y, t, r, p = (e[i + c] for e, i, c in zip(edges, ix, corner))
        bx, by = robocup.ball_field_position(x, y, t, r, p)
        out &= not (robocup.FIELD_X[0] <= bx <= robocup.FIELD_X[1]
                    and robocup.FIELD_Y[0] <= by <= robocup.FIELD_Y[1])
    return out


def test_ball_off_field_counts_and_brute_force():
    """171,702 of the thesis grid's cells have the ball off the field at all 32 corners and
    285,316 at the centre (the issue's probe, computed independently); the mask agrees with a
    corner-by-corner check on random cells."""
    thesis = b.GRIDS["thesis"]
    corners = b.off_field_mask(thesis, "corners")
    centre = b.off_field_mask(thesis, "centre")
    assert corners.sum() == 171_702 and centre.sum() == 285_316
    assert not (corners & ~centre).any()  # off at every corner: off at the centre too
    assert not (corners & b.terminal_mask(thesis)).any()
    rng = np.random.default_rng(0)
    for s in np.concatenate([rng.choice(np.flatnonzero(corners), 40),
                             rng.choice(np.flatnonzero(~corners), 40)]):
        assert _corners_off(thesis, s) == corners[s]
    with pytest.raises(ValueError, match="off-field test"):
        b.off_field_mask(thesis, "middle")


def test_teleport_targets_are_the_outermost_inner_cells():
    off = b.off_field_mask(COARSE, "corners").reshape(COARSE.shape)
    target = robocup.teleport_targets(off)
    assert off.any() and ((target >= 0) == off).all()
    for i, j, k, h, l in zip(*np.nonzero(off)):
        t = target[i, j, k, h, l]
        assert t < h and not off[i, j, k, t, l] and off[i, j, k, t + 1:h + 1, l].all()


def test_forbidden_successors_are_not_allowed():
    """An action that may enter a forbidden state costs inf; the others are as materialised."""
    tiny = b.BallGrid(n_x=5, n_y=4, n_theta=6, r_edges=(150.0, 450.0, 1350.0, 3150.0), n_phi=5)
    terminal = b.terminal_mask(tiny)
    args = b.off_field_operator_args(tiny, terminal, b.OffField("forbid", "corners"))
    forbidden = args["forbidden"]
    op = bd.FactoredMDP(b.factor_tables(tiny, 3000, 2000, seed=5), terminal, **args)
    plain = bd.FactoredMDP(op.tables, terminal)
    rng = np.random.default_rng(0)
    C = rng.integers(0, 5000, op.n_states).astype(np.uint16)
    C[terminal] = 0
    got = bd.q_costs(op, C) / bd.COST_UNIT
    base = bd.q_costs(plain, C) / bd.COST_UNIT
    t = op.tables
    nx, ny, nt, nr, nph = op.shape
    n_dropped = 0
    for s in range(op.n_states):
        if terminal[s]:
            continue
        i, j, k, h, l = np.unravel_index(s, op.shape)
        for a in range(op.n_actions):
            enters = False
            bk = (a * nr + h) * nph + l
            for rr in range(t.robot_ptr[a * nt + k], t.robot_ptr[a * nt + k + 1]):
                i2, j2 = i + t.robot_di[rr], j + t.robot_dj[rr]
                for bb in range(t.ball_ptr[bk], t.ball_ptr[bk + 1]):
                    if 0 <= i2 < nx and 0 <= j2 < ny and t.ball_h[bb] >= 0:
                        enters |= forbidden[np.ravel_multi_index(
                            (i2, j2, t.robot_k[rr], t.ball_h[bb], t.ball_l[bb]), op.shape)]
            if enters or not np.isfinite(base[s, a]):
                n_dropped += bool(enters and np.isfinite(base[s, a]))
                assert not np.isfinite(got[s, a])
            else:
                assert_allclose(got[s, a], base[s, a], rtol=1e-6)
    assert n_dropped > 100
    # value iteration under the reading ends on a fixed point whose allowed actions never
    # enter a forbidden state
    res = bd.value_iteration(op, "zero")
    assert res.converged and bd.sweep(op, res.costs.copy()) == 0


def _explicit_policy_matrix(op, policy):
    """The policy's transitions materialised: (P (N, N) dense, allowed (N,) bool); an
    action without ball rows is not allowed."""
    t = op.tables
    _, _, _, nr, nph = op.shape
    P = np.zeros((op.n_states, op.n_states))
    allowed = np.ones(op.n_states, dtype=bool)
    for s in np.flatnonzero(~op.terminal):
        _, _, _, h, l = np.unravel_index(s, op.shape)
        bk = (policy[s] * nr + h) * nph + l
        ok, rows = _explicit_rows(op, s, policy[s])
        allowed[s] = ok and t.ball_ptr[bk + 1] > t.ball_ptr[bk]
        if allowed[s]:
            for s2, p in rows:
                P[s, s2] += p
    return P, allowed


def test_policy_costs_equal_a_linear_solve():
    """A fixed policy's costs (``policy_costs``) against the linear solve C = 1 + P C on its
    materialised transitions: a state whose action is not allowed, or that can never end,
    costs the saturation; the others the solve's value (none reaches it here)."""
    tiny = b.BallGrid(n_x=5, n_y=4, n_theta=6, r_edges=(150.0, 450.0, 1350.0, 3150.0), n_phi=5)
    op = bd.FactoredMDP(b.factor_tables(tiny, 3000, 2000, seed=5), b.terminal_mask(tiny))
    greedy = bd.greedy(bd.q_costs(op, bd.value_iteration(op).costs), op.terminal)
    rng = np.random.default_rng(2)
    policy = greedy.copy()
    change = rng.random(op.n_states) < 0.1     # an arbitrary map: a tenth of its actions redrawn
    policy[change] = rng.integers(0, op.n_actions, change.sum())
    P, allowed = _explicit_policy_matrix(op, policy)
    sat = bd.SATURATED * bd.COST_UNIT
    ends = op.terminal.copy()                  # states with a path to a final state
    while True:
        more = ends | (allowed & (P[:, ends].sum(axis=1) > 0))
        if (more == ends).all():
            break
        ends = more
    fixed = op.terminal | ~allowed | ~ends
    want = np.where(op.terminal, 0.0, sat)
    free = np.flatnonzero(~fixed)
    A = np.eye(free.size) - P[np.ix_(free, free)]
    rhs = 1.0 + P[np.ix_(free, np.flatnonzero(fixed))] @ want[fixed]
    want[free] = np.linalg.solve(A, rhs)
    assert (~allowed & ~op.terminal).any() and free.size > 1000
    assert want[free].max() < sat                # the clip at the saturation never acts
    got = bd.policy_costs(op, policy)
    assert got.converged
    assert_allclose(got.costs, want, rtol=1e-9, atol=1e-6)
    assert (got.costs != bd.policy_costs(op, greedy).costs).any()


@pytest.mark.parametrize("states", ["leave", "forbid", "teleport"])
def test_policy_costs_of_the_greedy_policy_are_value_iterations(coarse_tables, states):
    """Rounded as the store is, the greedy policy's costs are value iteration's, state for
    state; unrounded they differ by the rounding only."""
    terminal = b.terminal_mask(COARSE)
    op = bd.FactoredMDP(coarse_tables, terminal,
                        **b.off_field_operator_args(COARSE, terminal, b.OffField(states)))
    res = bd.value_iteration(op)
    policy = bd.greedy(bd.q_costs(op, res.costs), terminal)
    got = bd.policy_costs(op, policy, rounded=True)
    assert got.converged
    assert_array_equal(np.rint(got.costs / bd.COST_UNIT).astype(np.uint16), res.costs)
    exact = bd.policy_costs(op, policy).costs
    live = res.costs < bd.SATURATED
    assert np.abs(exact - res.costs * bd.COST_UNIT)[live].max() < 0.5
    assert (exact[~live] == bd.SATURATED * bd.COST_UNIT).all()
