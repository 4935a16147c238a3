"""Acrobot discretisation, transitions, fan-out value iteration and evaluation (Sec. 5.3)."""
from __future__ import annotations

from math import pi

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import dp
from vqmdp.mdp import fanout
from vqmdp.sim import acrobot as sim
from vqmdp.tasks import acrobot
from vqmdp.tasks import acrobot_grid as ag

SMALL = ag.AcrobotGrid(12, 12, 24, 54)
SOLVED_GRID = ag.AcrobotGrid(36, 36, 24, 54)     # 10 deg angles (final cells exist), coarse velocities


@pytest.fixture(scope="module")
def solved():
    """A map on a coarse-velocity grid: 200 sweeps are enough for these checks."""
    mdp = ag.build_mdp(SOLVED_GRID)
    return mdp, fanout.value_iteration(mdp, theta=1e-5, max_sweeps=200, tie_order=ag.TIE_ORDER)


# ----------------------------------------------------------------------------- fan-out MDPs
def random_fanout(N=300, M=3, K=4, seed=0):
    rng = np.random.default_rng(seed)
    succ = rng.integers(0, N, size=(N, M, K)).astype(np.int32)
    succ[rng.random((N, M, K)) < 0.05] = fanout.FAILURE
    terminal = rng.random(N) < 0.1
    return fanout.FanoutMDP(succ, np.array([-0.2, -0.3, -0.25]), terminal, 0.0, -1000.0)


def test_fanout_value_iteration_equals_the_general_solver():
    mdp = random_fanout()
    res = fanout.value_iteration(mdp, theta=1e-10)
    ref = dp.value_iteration(fanout.to_sparse(mdp), theta=1e-10)
    assert_allclose(res.V, ref.V[:-1], atol=1e-7)
    assert ref.V[-1] == -1000.0
    Q = dp.q_values(fanout.to_sparse(mdp), ref.V)[:-1]
    assert_allclose(fanout.q_values(mdp, res.V), Q, atol=1e-7)
    free = ~mdp.terminal
    assert_allclose(Q[free, res.policy[free]], Q[free].max(axis=1), atol=1e-7)


def test_fanout_ties_follow_the_given_order():
    succ = np.zeros((2, 3, 4), np.int32)
    succ[:, :, :] = 1                                 # every action leads to the final state 1
    mdp = fanout.FanoutMDP(succ, np.full(3, -0.2), [False, True], 0.0, -1000.0)
    assert fanout.greedy(mdp, [0.0, 0.0], tie_order=ag.TIE_ORDER)[0] == 1   # tau = 0
    assert fanout.greedy(mdp, [0.0, 0.0])[0] == 0
    with pytest.raises(ValueError, match="tie_order"):
        fanout.greedy(mdp, [0.0, 0.0], tie_order=(0, 0, 1))


def test_resumed_value_iteration_equals_an_uninterrupted_one():
    mdp = random_fanout(seed=3)
    full = fanout.value_iteration(mdp, theta=1e-9)
    part = fanout.value_iteration(mdp, theta=1e-9, max_sweeps=4)
    assert not part.converged and part.sweeps == 4
    rest = fanout.value_iteration(mdp, theta=1e-9, V0=part.V, residuals0=part.residuals)
    assert rest.sweeps == full.sweeps
    assert_array_equal(rest.V, full.V)
    assert_array_equal(rest.residuals, full.residuals)


# ----------------------------------------------------------------------------- cells
def test_normal_grid_sizes():
    g = ag.GRIDS["normal"]
    assert g.n_states == 30_233_088 and g.n_states_full == 60_466_176
    assert g.slice_size == 46_656 and g.shape == (18, 36, 144, 324)
    assert_allclose(np.rad2deg(g.widths()), [10, 10, 10, 10])


def test_cell_index_is_eq_5_5_and_mirror_is_an_involution():
    g = ag.GRIDS["normal"]
    rng = np.random.default_rng(1)
    i1, i2 = rng.integers(0, 18, 200), rng.integers(0, 36, 200)
    j1, j2 = rng.integers(0, 144, 200), rng.integers(0, 324, 200)
    w = g.widths()
    x = np.stack([(i1 + 0.5) * w[0], (i2 + 0.5) * w[1], -g.velocity_limits[0] + (j1 + 0.5) * w[2],
                  -g.velocity_limits[1] + (j2 + 0.5) * w[3]], axis=1)
    idx, mir = ag.cell_of(g, x)
    assert_array_equal(idx, 1_679_616 * i1 + 46_656 * i2 + 324 * j1 + j2)
    assert not mir.any()
    midx, mmir = ag.cell_of(g, acrobot.mirror(x))
    assert_array_equal(midx, idx) and mmir.all()
    back = ag.mirror_cell(g, *ag.mirror_cell(g, i1, i2, j1, j2))
    for a, b in zip(back, (i1, i2, j1, j2)):
        assert_array_equal(a, b)


def test_out_of_domain_is_failure():
    g = ag.GRIDS["normal"]
    v1, v2 = g.velocity_limits
    idx, _ = ag.cell_of(g, [[0.1, 0.1, v1 * 1.0001, 0], [0.1, 0.1, 0, -v2 * 1.0001],
                            [0.1, 0.1, v1, -v2]])
    assert_array_equal(idx[:2], fanout.FAILURE)
    assert idx[2] >= 0                                   # the domain's edge is inside


def test_success_cells_against_brute_force():
    for g in (ag.GRIDS["normal"], ag.AcrobotGrid(40, 30, 2, 2)):
        ok = ag.success_cells(g)
        w1, w2 = 2 * pi / g.n_theta1, 2 * pi / g.n_theta2
        u = np.linspace(0, 1, 81)
        # 81 x 81 samples of each cell, edges included: (n_theta1, 81, n_theta2, 81)
        t1 = ((np.arange(g.n_theta1)[:, None] + u) * w1)[:, :, None, None]
        t2 = ((np.arange(g.n_theta2)[:, None] + u) * w2)[None, None]
        sampled = acrobot.height(t1, t2).min(axis=(1, 3))
        assert np.all(sampled[ok] >= acrobot.HEIGHT - 1e-12)
        assert np.all(sampled[~ok] < acrobot.HEIGHT + 1e-4)
    normal = ag.success_cells(ag.GRIDS["normal"])
    # mirror-symmetric; five (theta1, theta2) cells in the stored half
    assert_array_equal(normal, normal[::-1, ::-1])
    assert normal[:18].sum() == 5


def test_starts_are_14167_for_the_normal_map():
    assert len(sim.start_states(ag.GRIDS["normal"])) == 14_167


# ----------------------------------------------------------------------------- transitions
def test_transitions_are_four_rk4_samples_and_mirror_onto_mirrored_transitions():
    g = ag.GRIDS["normal"]
    term = ag.terminal_mask(g)
    rng = np.random.default_rng(2)
    states = rng.integers(0, g.n_states, 40)
    w = g.widths()
    v1, v2 = g.velocity_limits
    for s in states:
        block = ag.successors(g, int(s), 1, term)[0]
        j2, j1 = s % 324, (s // 324) % 144
        i2, i1 = (s // 46_656) % 36, s // 1_679_616
        for a, tau in enumerate(acrobot.TORQUES):
            for c in range(4):
                x = np.array([(i1 + 0.5) * w[0], (i2 + 0.5) * w[1],
                              -v1 + (j1 + (c >> 1)) * w[2], -v2 + (j2 + (c & 1)) * w[3]])
                end = acrobot.rk4_step(x, tau, 0.2)
                if term[s]:
                    continue
                assert block[a, c] == ag.cell_of(g, end)[0][0]
                # the mirrored start under -tau ends in the mirror of the same cell
                mend = acrobot.rk4_step(acrobot.mirror(x), -tau, 0.2)
                assert ag.cell_of(g, mend)[0][0] == block[a, c]


def test_small_grid_chain_solves_and_reads_the_map_under_the_mirror(solved):
    """On a coarse grid the map is solved; its policy reads the same under the mirror."""
    g = SOLVED_GRID
    mdp, res = solved
    assert mdp.terminal.sum() == 5 * g.slice_size
    assert np.all(res.V <= 0) and np.all(res.V[mdp.terminal] == 0)
    assert np.all(res.V >= ag.FAILURE_VALUE - 0.2 * res.sweeps)
    # states off the cell boundaries (the starts' zero velocities lie on one)
    rng = np.random.default_rng(5)
    v1, v2 = g.velocity_limits
    x = np.column_stack([rng.uniform(0, 2 * pi, 50), rng.uniform(0, 2 * pi, 50),
                         rng.uniform(-v1, v1, 50), rng.uniform(-v2, v2, 50)])
    a = ag.torque_index(g, res.policy, x)
    am = ag.torque_index(g, res.policy, acrobot.mirror(x))
    assert_array_equal(am, 2 - a)


# ----------------------------------------------------------------------------- evaluation
def _minimum_rule_by_hand(x, max_time):
    """Eq. 5.8 integrated step by step with the numpy RK4: (status, time)."""
    v1, v2 = acrobot.VELOCITY_LIMITS
    x = np.array(x, dtype=float)
    for d in range(int(round(max_time / 0.2))):
        tau = -1.0 if x[2] > 0 else 1.0
        for k in range(10):
            x = acrobot.rk4_step(x, tau, 0.02)
            t = round((10 * d + k + 1) * 0.02, 10)
            if acrobot.height(x[0], x[1]) >= acrobot.HEIGHT:
                return sim.SUCCESS, t
            if abs(x[2]) > v1 or abs(x[3]) > v2:
                return sim.FAILED, t
    return sim.UNFINISHED, max_time


def test_minimum_rule_is_eq_5_8():
    starts = np.array([[0.3, 0.2, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [2.0, -1.0, 0.5, -0.3],
                       [5.5, 1.0, -1.0, 2.0]])
    ev = sim.evaluate(SMALL, "minimum", starts, max_time=40.0)
    for k, x in enumerate(starts):
        status, t = _minimum_rule_by_hand(x, 40.0)
        assert ev.status[k] == status
        assert ev.times_s[k] == pytest.approx(t, abs=1e-9)
    # away from theta1_dot = 0 the rule is antisymmetric, so mirrored starts behave alike
    x = starts[2:3]
    m = sim.evaluate(SMALL, "minimum", acrobot.mirror(x), max_time=40.0)
    o = sim.evaluate(SMALL, "minimum", x, max_time=40.0)
    assert m.status[0] == o.status[0] and m.times_s[0] == pytest.approx(o.times_s[0], abs=0.021)


def test_evaluation_matches_the_trajectory_recorder(solved):
    g = SOLVED_GRID
    mdp, res = solved
    starts = sim.start_states(g)[::997]
    ev = sim.evaluate(g, res.policy, starts, max_time=60.0)
    for k, x0 in enumerate(starts):
        tr = sim.trajectory(g, res.policy, x0, max_time=60.0)
        if ev.status[k] == sim.SUCCESS:
            assert tr["y2"][-1] >= acrobot.HEIGHT and tr["t_s"][-1] == pytest.approx(ev.times_s[k])
            assert np.all(tr["y2"][:-1] < acrobot.HEIGHT)


# ----------------------------------------------------------------------------- gymnasium
def test_gymnasium_observation_is_our_state():
    gym = pytest.importorskip("gymnasium")
    from vqmdp.tasks.acrobot_gym import observation_to_state

    env = gym.make("Acrobot-v1")
    obs, _ = env.reset(seed=4)
    for _ in range(30):
        obs, *_ = env.step(2)
    raw = np.array(env.unwrapped.state)
    ours = observation_to_state(obs)
    assert_allclose(np.cos(ours[:2]), np.cos(raw[:2]), atol=1e-6)
    assert_allclose(np.sin(ours[:2]), np.sin(raw[:2]), atol=1e-6)
    assert_allclose(ours[2:], raw[2:], atol=1e-6)
    # one env step is our RK4 over 0.2 s with the same torque (gymnasium: the "book" dynamics)
    env.step(0)
    ours_next = acrobot.rk4_step(raw, -1.0, 0.2)
    theirs = np.array(env.unwrapped.state)
    assert abs(ours_next[2]) < 4 * pi and abs(ours_next[3]) < 9 * pi     # no clipping here
    assert_allclose(np.cos(theirs[:2]), np.cos(ours_next[:2]), atol=1e-6)
    assert_allclose(theirs[2:], ours_next[2:], atol=1e-6)


def test_a_map_swings_up_gymnasium_acrobot(solved):
    pytest.importorskip("gymnasium")
    from vqmdp.tasks.acrobot_gym import MapPolicy, run_episodes

    mdp, res = solved
    episodes = run_episodes(MapPolicy(SOLVED_GRID, res.policy), episodes=5, seed=11)
    assert all(e["terminated"] for e in episodes)            # y2 > 1 within 500 steps
    lazy = run_episodes(lambda obs: 1, episodes=2, seed=11)   # no torque never gets there
    assert not any(e["terminated"] for e in lazy)


# ----------------------------------------------------------------------------- workflow steps
def test_chunked_transitions_and_resumed_value_iteration(tmp_path, monkeypatch):
    from vqmdp import store
    from vqmdp.checkpoint import Checkpoint
    from vqmdp.experiments import acrobot as exp

    g = ag.AcrobotGrid(36, 36, 6, 9)
    exp.transitions(g, tmp_path / "mdp.zarr")
    whole = ag.build_mdp(g)
    stored = exp.load_mdp(tmp_path / "mdp.zarr")
    assert_array_equal(stored.succ, whole.succ)
    assert_array_equal(stored.terminal, whole.terminal)
    ref = fanout.value_iteration(whole, theta=1e-5, max_sweeps=5000, tie_order=ag.TIE_ORDER)
    # a run killed after some sweeps leaves a checkpoint; the rerun resumes and ends the same
    saves = []
    real_save = Checkpoint.save

    def save_then_die(self, step, arrays, progress=None):
        real_save(self, step, arrays, progress)
        saves.append(step)
        if step >= 7:
            raise KeyboardInterrupt

    monkeypatch.setattr(Checkpoint, "save", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        exp.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-5, 5000,
                          checkpoint_every_seconds=0.0)
    monkeypatch.setattr(Checkpoint, "save", real_save)
    res = exp.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-5, 5000,
                            checkpoint_every_seconds=1e9)
    assert saves[-1] == 7 and res.sweeps == ref.sweeps
    assert_array_equal(store.read_array(tmp_path / "vi.zarr", "V"), ref.V)
    assert_array_equal(store.read_array(tmp_path / "vi.zarr", "policy"), ref.policy)
    assert store.read_attrs(tmp_path / "vi.zarr")["size_bits"] == 2 * g.n_states


def test_vq_chain_on_a_tiny_grid(tmp_path):
    """Transitions -> value iteration -> VQ maps of the slices -> evaluation, every measure."""
    import pandas as pd

    from vqmdp import store
    from vqmdp.experiments import acrobot as exp
    from vqmdp.experiments import acrobot_vq as vqexp

    g = ag.AcrobotGrid(36, 36, 6, 9)
    exp.transitions(g, tmp_path / "mdp.zarr")
    exp.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-5, 5000)
    V = store.read_array(tmp_path / "vi.zarr", "V")
    policy = store.read_array(tmp_path / "vi.zarr", "policy").astype(np.int64)
    mdp = exp.load_mdp(tmp_path / "mdp.zarr")
    for measure in vqexp.MEASURES:
        d = vqexp.distortion_table(mdp, V, policy, g, measure)
        assert d.shape == (18 * 36, g.slice_size, 3)
        flat = d.reshape(-1, 3)
        assert np.all(flat[np.arange(g.n_states), policy] == 0)       # pi's own action is free
        assert np.all(flat[V < vqexp.VALUE_FLOOR] == 0)
        out = tmp_path / f"{measure}.zarr"
        vqexp.compress(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", out, [1, 2, 4, 648], 50,
                       measure=measure)
        _, maps = vqexp.load_vqmaps(out)
        assert maps[1].size_bits == g.slice_size * 2                  # N_c = 1: one codeword
        assert maps[4].size_bits == 648 * 2 + 4 * g.slice_size * 2    # Eq. 3.18
        if measure == "state_value":
            # 648 codewords for 648 slices: the map itself comes back (zero distortion)
            lossless = maps[648].to_policy()
            assert np.all(flat[np.arange(g.n_states), lossless] == 0)
            totals = [float(np.take_along_axis(d, maps[c].codebook[maps[c].omega][..., None],
                                               axis=2).sum()) for c in (1, 2, 4)]
            assert totals[0] >= totals[1] >= totals[2]                 # doubling never hurts
    # every start of the thesis's set, each run for 2 s of simulated time (a failing trial runs
    # to the limit: 20 s made this the suite's slowest unit test)
    df = vqexp.evaluate_vqmaps(tmp_path / "state_value.zarr", tmp_path / "t55.csv",
                               tmp_path / "t56.csv", max_time=2.0)
    assert list(df["n_codewords"]) == [1, 2, 4, 648] and (df["trials"] == 14_167).all()
    assert pd.read_csv(tmp_path / "t55.csv")["n_codewords"].astype(str).tolist()[-1] == "all d(s, a)"
