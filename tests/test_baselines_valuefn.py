"""vqmdp.baselines.valuefn: acting from a value function by Monte Carlo look-ahead (Sec. 2.4.1,
Eq. 2.19-2.20), values at z bits (Sec. 2.4.2), runs in the continuous world (Sec. 2.4.4)."""
from __future__ import annotations

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.stats import norm

from conftest import ref_penalty
from vqmdp import dp
from vqmdp.baselines import valuefn as vfn
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle

NO_NOISE = puddle.PuddleParams(sigma=0.0)
ELL = 20_000


# ----------------------------------------------------------------------------- quantisation
def test_quantise_hand_values():
    # [-10, 0] onto 0..3: (V + 10)/10 * 3 = 0, 0.75, 1.5, 3 -> 0, 1, 2, 3 (1.5 rounds up)
    q = vfn.quantise([-10.0, -7.5, -5.0, 0.0], 2)
    assert (q.low, q.high, q.levels) == (-10.0, 0.0, 3)
    assert_array_equal(q.codes, [0, 1, 2, 3])
    assert_allclose(q.decode(), [-10.0, -20 / 3, -10 / 3, 0.0], rtol=0, atol=1e-12)
    # one bit: 0, 0.25, 0.5, 1 -> 0, 0, 1, 1
    assert_array_equal(vfn.quantise([-10.0, -7.5, -5.0, 0.0], 1).codes, [0, 0, 1, 1])


def test_quantise_eight_bits_error_bound():
    v = np.random.default_rng(0).uniform(-80.0, 0.0, 1000)
    q = vfn.quantise(v, 8)
    step = (v.max() - v.min()) / 255
    assert q.codes.max() == 255 and q.codes.min() == 0
    assert np.abs(q.decode() - v).max() <= step / 2 + 1e-12
    assert np.abs(vfn.quantise(v, 16).decode() - v).max() <= step / 257 / 2 + 1e-12


def test_quantise_given_scale_saturates_and_constant():
    q = vfn.quantise([-20.0, -5.0, 5.0], 3, low=-10.0, high=0.0)
    assert_array_equal(q.codes, [0, 4, 7])          # -5 -> 3.5 -> 4 (half up)
    assert_array_equal(vfn.quantise([2.0, 2.0], 8).codes, [0, 0])
    assert_allclose(vfn.quantise([2.0, 2.0], 8).decode(), [2.0, 2.0])
    for z in (0, 33):
        with pytest.raises(ValueError, match="z"):
            vfn.quantise([1.0, 2.0], z)
    with pytest.raises(ValueError, match="finite"):
        vfn.quantise([1.0, np.nan], 8)


# ----------------------------------------------------------------------------- table
@pytest.fixture(scope="module")
def solved10():
    model = puddle.build_model(10)
    return model, dp.value_iteration(model, theta=1e-10)


@pytest.fixture(scope="module")
def solved20():
    # the value functions of Sec. 2.4.4 start at N = 20^2; at 10^2 a step (0.05) is half a cell,
    # so look-ahead samples mostly read the agent's own cell and ties trap it
    model = puddle.build_model(20)
    return model, dp.value_iteration(model, theta=1e-10)


def test_table_size_and_reading(solved10):
    model, res = solved10
    for z in (8, 16):
        vf = vfn.table(res.V, 10, z)
        assert vf.size_bits == 100 * z                       # z N (Sec. 2.2.1)
        assert vf.n_layers == 1 and vf.kind == "table"
    assert vfn.table(res.V, 10).size_bits == 100 * 64        # unquantised float64
    vf = vfn.table(res.V, 10)
    pts = np.random.default_rng(1).random((500, 2))
    pts = np.vstack([pts, [[1.0, 1.0], [0.0, 1.0], [1.0, 0.3], [0.1, 0.1]]])
    cells = puddle.grid(10).index(pts[:, ::-1], clip=True)   # grid axes are (y, x)
    assert_array_equal(vf(pts), res.V[cells])
    # z bits: the decoded table, min and max kept exactly
    vf8 = vfn.table(res.V, 10, 8)
    assert_allclose(vf8(pts), vf8.values[cells])
    assert vf8.values.min() == res.V.min() and abs(vf8.values.max() - res.V.max()) < 1e-12
    step = (res.V.max() - res.V.min()) / 255
    assert np.abs(vf8.values - res.V).max() <= step / 2 + 1e-12
    assert_array_equal(vf8.with_bits(None).values, res.V)
    assert_array_equal(vf8.with_bits(16).values, vfn.table(res.V, 10, 16).values)


def test_table_rejects_wrong_sizes():
    with pytest.raises(ValueError, match="n\\*n"):
        vfn.table(np.zeros(99), 10)
    with pytest.raises(ValueError, match="positive"):
        vfn.ValueFunctionPolicy(vfn.table(np.zeros(4), 2), 0)
    with pytest.raises(TypeError):
        vfn.ValueFunctionPolicy(np.zeros(4), 10)
    with pytest.raises(ValueError, match="shape"):
        vfn.ValueFunctionPolicy(vfn.table(np.zeros(4), 2), 3).q_hat(np.zeros((3, 3)))


# ----------------------------------------------------------------------------- Eq. 2.19
def test_q_hat_without_noise_is_reward_plus_value_at_the_step():
    """sigma = 0: every sample is x + u (stopped at the wall), Q^ = r_x + V(x + u) exactly."""
    V = np.random.default_rng(2).uniform(-50, -1, 100)
    pol = vfn.ValueFunctionPolicy(vfn.table(V, 10), 3, params=NO_NOISE)
    pts = np.array([[0.5, 0.5], [0.43, 0.74], [0.02, 0.3], [0.99, 0.61], [0.3, 0.01]])
    Q = pol.q_hat(pts)
    for k, (x, y) in enumerate(pts):
        r = -1.0 - ref_penalty(x, y)
        for a, (ux, uy) in enumerate(puddle.CONTROLS):
            nx, ny = min(1.0, max(0.0, x + ux)), min(1.0, max(0.0, y + uy))
            cell = min(9, int(ny * 10)) * 10 + min(9, int(nx * 10))
            assert Q[k, a] == pytest.approx(r + V[cell], abs=1e-12)


def test_sample_in_goal_reads_the_final_value():
    # 15 x 15 cells: the cell [13/15, 14/15)^2 straddles x = 0.9, so the rule matters
    V = np.full(225, -5.0)
    pol = vfn.ValueFunctionPolicy(vfn.table(V, 15), 1, params=NO_NOISE)
    Q = pol.q_hat([[0.92, 0.88]])[0]
    r = -1.0 - ref_penalty(0.92, 0.88)
    LEFT, RIGHT, DOWN, UP = range(4)
    assert Q[UP] == pytest.approx(r)                     # (0.92, 0.93) is in X_f: value 0
    assert Q[RIGHT] == pytest.approx(r - 5.0)            # (0.97, 0.88) is not
    assert pol.actions([[0.92, 0.88]])[0] == UP
    other = vfn.ValueFunctionPolicy(vfn.table(V, 15), 1, params=NO_NOISE, final_value=-7.0)
    assert other.q_hat([[0.92, 0.88]])[0, UP] == pytest.approx(r - 7.0)


def _edges(n):
    return np.arange(n + 1) / n


def _exact_q(V, n, x, y):
    """Q(x, a) of Eq. 2.21 for the table V at a point far from the walls: Gaussian cell masses."""
    V2 = V.reshape(n, n)
    for a, (ux, uy) in enumerate(puddle.CONTROLS):
        px = np.diff(norm.cdf((_edges(n) - x - ux) / puddle.SIGMA))
        py = np.diff(norm.cdf((_edges(n) - y - uy) / puddle.SIGMA))
        mean = py @ V2 @ px
        sd = np.sqrt(np.outer(py, px).ravel() @ (V2.ravel() - mean) ** 2)
        yield a, -1.0 - ref_penalty(x, y) + mean, sd


@pytest.fixture(scope="module")
def q_centres(solved20):
    model, res = solved20
    centres = puddle.grid(20).centers()[:, ::-1]
    pol = vfn.ValueFunctionPolicy(vfn.table(res.V, 20), ELL)
    return centres, pol.q_hat(centres, seed=3)


def test_q_hat_converges_to_the_action_value(solved20, q_centres):
    """Interior cell centres: Q^ with l = 20000 within 5 standard errors of Eq. 2.21."""
    _, res = solved20
    centres, Q = q_centres
    inner = np.all((centres > 0.12) & (centres < 0.88), axis=1)
    z = []
    for k in np.flatnonzero(inner):
        for a, q, sd in _exact_q(res.V, 20, *centres[k]):
            se = sd / np.sqrt(ELL)
            assert abs(Q[k, a] - q) <= 5 * se + 1e-9, (centres[k], a)
            if sd > 0:
                z.append((Q[k, a] - q) / se)
    assert len(z) > 100 and 0.7 < np.std(z) < 1.3       # the error is Monte Carlo noise


def test_argmax_agent_matches_the_greedy_map(solved20, q_centres):
    """Eq. 2.20 at cell centres with many samples picks the DP map's action (Eq. 2.12) on most
    cells; the two differ only where Q at the centre and Q averaged over the cell disagree."""
    model, res = solved20
    _, Q = q_centres
    greedy = np.argmax(dp.q_values(model, res.V), axis=1)
    free = ~model.terminal
    agree = (np.argmax(Q, axis=1) == greedy)[free]
    assert agree.mean() >= 0.85
    # where the DP's best action wins clearly, the agent always agrees
    Qd = dp.q_values(model, res.V)
    srt = np.sort(Qd, axis=1)
    clear = free & (srt[:, -1] - srt[:, -2] > 2.0)
    assert clear.sum() > 30
    assert np.all(np.argmax(Q, axis=1)[clear] == greedy[clear])


def test_common_noise_estimates_the_same_values(solved20, q_centres):
    _, res = solved20
    centres, Q = q_centres
    Qc = vfn.ValueFunctionPolicy(vfn.table(res.V, 20), ELL, common_noise=True).q_hat(centres, 3)
    inner = np.all((centres > 0.12) & (centres < 0.88), axis=1)
    assert np.abs(Qc - Q)[inner].max() < 1.5
    assert not np.array_equal(Qc, Q)


# ----------------------------------------------------------------------------- runs
def _ref_run_no_noise(V, n, start, max_steps, interpolate=False):
    """The agent of Sec. 2.4.1 without noise, written out: (returns reached and left, steps)."""
    def value(x, y):
        if x > 0.9 and y > 0.9:
            return 0.0
        if not interpolate:
            return V[min(n - 1, int(y * n)) * n + min(n - 1, int(x * n))]
        fx, fy = x * n - 0.5, y * n - 0.5
        i0, j0 = int(np.floor(fx)), int(np.floor(fy))
        tx, ty = fx - i0, fy - j0
        c = lambda i: min(n - 1, max(0, i))  # noqa: E731
        v = lambda j, i: V[c(j) * n + c(i)]  # noqa: E731
        return ((1 - ty) * ((1 - tx) * v(j0, i0) + tx * v(j0, i0 + 1))
                + ty * ((1 - tx) * v(j0 + 1, i0) + tx * v(j0 + 1, i0 + 1)))

    x, y = start
    reached, left, t = 0.0, 0.0, 0
    while t < max_steps and not (x > 0.9 and y > 0.9):
        q = [value(*sim.wall_step(x, y, x + ux, y + uy)) for ux, uy in puddle.CONTROLS]
        a = int(np.argmax(q))
        left += -1.0 - ref_penalty(x, y)
        x, y = sim.wall_step(x, y, x + puddle.CONTROLS[a, 0], y + puddle.CONTROLS[a, 1])
        reached += -1.0 - ref_penalty(x, y)
        t += 1
    return reached, left, t


@pytest.mark.parametrize("interpolate", [False, True])
def test_runs_without_noise_match_a_written_out_agent(solved20, interpolate):
    _, res = solved20
    from vqmdp.baselines import interpolation
    vf = interpolation.interpolated(res.V, 20) if interpolate else vfn.table(res.V, 20)
    pol = vfn.ValueFunctionPolicy(vf, 2, params=NO_NOISE)
    starts = np.array([[0.05, 0.55], [0.35, 0.15], [0.3, 0.95], [0.5, 0.6], [0.95, 0.95],
                       [0.01, 0.01], [0.77, 0.33]])
    ev = vfn.evaluate_value_policy(pol, starts, max_steps=200)
    for k, s in enumerate(starts):
        reached, left, t = _ref_run_no_noise(res.V, 20, s, 200, interpolate)
        assert ev.steps[k] == t
        assert ev.return_reached[k] == pytest.approx(reached, abs=1e-9)
        assert ev.return_left[k] == pytest.approx(left, abs=1e-9)
        assert ev.capped[k] == (t == 200)
    assert ev.steps[4] == 0 and ev.starts_in_goal[4] and not ev.capped[4]
    # most runs reach the goal; without noise a start on a cell edge may swing between cells
    assert ev.capped.sum() <= 1


def test_return_conventions_differ_by_start_and_end_penalties(solved20):
    """return_left charges the point left, return_reached the point reached: their difference
    is r(start) - r(end) for every run."""
    _, res = solved20
    pol = vfn.ValueFunctionPolicy(vfn.table(res.V, 20, 8), 10)
    starts = sim.start_points(12)
    ev = pol.evaluate(starts, seed=5, max_steps=300)
    diff = ev.return_left - ev.return_reached
    start_pen = ref_penalty(starts[:, 0], starts[:, 1])
    # end points lie in X_f, where the penalty is 0: diff = r(start) - r(end) = -pen(start)
    assert not ev.capped.any()
    assert_allclose(diff[~ev.starts_in_goal], -start_pen[~ev.starts_in_goal], atol=1e-9)


def test_constant_values_trap_the_agent_on_the_left_wall():
    """All actions tie, so Eq. 2.20 takes a_left for ever: every run outside X_f is capped."""
    pol = vfn.ValueFunctionPolicy(vfn.table(np.zeros(16), 4), 5)
    starts = np.array([[0.5, 0.5], [0.05, 0.2], [0.95, 0.95]])
    ev = pol.evaluate(starts, seed=0, max_steps=50)
    assert_array_equal(ev.steps, [50, 50, 0])
    assert_array_equal(ev.capped, [True, True, False])
    assert ev.summary()["capped_runs"] == 2


def test_deterministic_seeds_and_the_summary_of_the_maps(solved20):
    _, res = solved20
    pol = vfn.ValueFunctionPolicy(vfn.table(res.V, 20, 8), 10)
    starts = sim.start_points(15)
    a, b = pol.evaluate(starts, seed=7), pol.evaluate(starts, seed=7)
    c = pol.evaluate(starts, seed=8)
    assert_array_equal(a.return_reached, b.return_reached)
    assert_array_equal(a.steps, b.steps)
    assert not np.array_equal(a.return_reached, c.return_reached)
    assert abs(a.return_reached.mean() - c.return_reached.mean()) < 2.0
    s = a.summary()
    assert s.keys() == sim.evaluate(res.policy, 20, starts).summary().keys()
    assert s["n_runs"] == 225 and s["starts_in_goal"] == int(a.starts_in_goal.sum())
    assert_array_equal(pol.q_hat(starts[:5], 9), pol.q_hat(starts[:5], 9))


def test_independent_of_thread_count(solved20):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    _, res = solved20
    pol = vfn.ValueFunctionPolicy(vfn.table(res.V, 20, 16), 10)
    starts = sim.start_points(10)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = pol.evaluate(starts, seed=3)
        numba.set_num_threads(2)
        two = pol.evaluate(starts, seed=3)
    finally:
        numba.set_num_threads(before)
    assert_array_equal(one.return_reached, two.return_reached)


def test_value_agent_is_about_as_good_as_the_map(solved20):
    """Sec. 2.4.4: with l = 100 samples and 16-bit values the plain table does about as well
    as the state-action map of the same grid (Fig. 2.18)."""
    model, res = solved20
    starts = sim.start_points(40)
    map_j = sim.evaluate(res.policy, 20, starts, seed=1).summary()["minus_J_steps"]
    ev = vfn.ValueFunctionPolicy(vfn.table(res.V, 20, 16), 100).evaluate(starts, seed=1)
    assert ev.summary()["capped_runs"] == 0
    assert abs(ev.summary()["minus_J_steps"] - map_j) < 1.0


@pytest.mark.slow
def test_thesis_scale_table_at_40():
    """N = 40^2, (l, z) = (100, 16), 10^5 starts: -J near the map's 20.54 (Fig. 2.13/2.18)."""
    model = puddle.build_model(40)
    res = dp.value_iteration(model)
    starts = sim.start_points(300)
    map_j = sim.evaluate(res.policy, 40, starts, seed=2).summary()["minus_J_steps"]
    s = vfn.ValueFunctionPolicy(vfn.table(res.V, 40, 16), 100).evaluate(starts, seed=2).summary()
    assert s["capped_runs"] == 0
    assert abs(s["minus_J_steps"] - map_j) < 0.5
