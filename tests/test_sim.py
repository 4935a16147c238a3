"""vqmdp.sim.puddle: runs of a map in the continuous world (Sec. 2.3.4, Fig. 2.7)."""
from __future__ import annotations

import numba
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import stats

from conftest import ref_penalty
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle

LEFT, RIGHT, DOWN, UP = range(4)
NO_NOISE = puddle.PuddleParams(sigma=0.0)


@pytest.fixture(scope="module")
def policy10(vi10):
    return vi10[1].policy


@pytest.fixture(scope="module")
def starts():
    return sim.start_points(20)


# ----------------------------------------------------------------------------- wall rule
@pytest.mark.parametrize("start, target, expected", [
    ((0.99, 0.5), (1.02, 0.53), (1.0, 0.51)),      # t = 1/3 of the way
    ((1.0, 0.5), (1.03, 0.52), (1.0, 0.5)),        # on the wall, stepping outward: stays
    ((0.0, 0.3), (-0.05, 0.31), (0.0, 0.3)),
    ((0.5, 0.5), (0.55, 0.52), (0.55, 0.52)),      # inside: unchanged
    ((0.5, 0.02), (0.52, -0.02), (0.51, 0.0)),     # bottom wall halfway
    ((0.98, 0.02), (1.02, -0.02), (1.0, 0.0)),     # exactly through the corner
    # x = 1 at t = 0.02 / 0.04 = 1/2, y = 1 at t = 0.03 / 0.08 = 3/8: the top wall first
    ((0.98, 0.97), (1.02, 1.05), (0.98 + 0.375 * 0.04, 1.0)),
])
def test_wall_step_hand_cases(start, target, expected):
    got = sim.wall_step(*start, *target)
    assert_allclose(got, expected, atol=1e-12)
    assert 0.0 <= got[0] <= 1.0 and 0.0 <= got[1] <= 1.0


def test_start_points():
    assert_allclose(sim.start_points(2), [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    pts = sim.start_points(1000)
    assert pts.shape == (10 ** 6, 2)
    assert_allclose(pts[[0, 1, 1000, -1]], [[0.0005, 0.0005], [0.0015, 0.0005],
                                            [0.0005, 0.0015], [0.9995, 0.9995]])


# ----------------------------------------------------------------------------- randomness
def test_deterministic_for_a_seed(policy10, starts):
    a = sim.evaluate(policy10, 10, starts, seed=11)
    b = sim.evaluate(policy10, 10, starts, seed=11)
    c = sim.evaluate(policy10, 10, starts, seed=12)
    assert_array_equal(a.return_reached, b.return_reached)
    assert_array_equal(a.return_left, b.return_left)
    assert_array_equal(a.steps, b.steps)
    assert not np.array_equal(a.return_reached, c.return_reached)
    # but statistically the same
    assert abs(a.return_reached.mean() - c.return_reached.mean()) < 1.5


def test_independent_of_thread_count(policy10, starts):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = sim.evaluate(policy10, 10, starts, seed=3)
        numba.set_num_threads(2)
        two = sim.evaluate(policy10, 10, starts, seed=3)
    finally:
        numba.set_num_threads(before)
    assert_array_equal(one.return_reached, two.return_reached)
    assert_array_equal(one.steps, two.steps)


def test_runs_depend_only_on_their_own_key(policy10, starts):
    """A start's run does not depend on which other starts are evaluated with it."""
    full = sim.evaluate(policy10, 10, starts, seed=5)
    # same keys for the first k starts: the generator draws them in order
    part = sim.evaluate(policy10, 10, starts[:50], seed=5)
    assert_array_equal(part.return_reached, full.return_reached[:50])


# ----------------------------------------------------------------------------- returns
def test_penalty_conventions_differ_by_start_penalty(policy10, starts):
    ev = sim.evaluate(policy10, 10, starts, seed=1)
    reached = ~ev.capped
    assert reached.all()
    start_pen = ref_penalty(starts[:, 0], starts[:, 1])
    assert (start_pen > 0).sum() > 20
    assert_allclose(ev.return_left - ev.return_reached, -start_pen, atol=1e-9)
    # every step costs at least 1
    assert np.all(ev.return_reached <= -ev.steps + 1e-12)
    s = ev.summary()
    assert s["n_runs"] == 400 and s["capped_runs"] == 0
    assert s["minus_J_steps"] == pytest.approx(-ev.return_reached.mean())
    assert s["minus_J_steps_penalty_left"] - s["minus_J_steps"] == pytest.approx(start_pen.mean())
    # the thesis's N = 10^2 map gives -J = 21.29 on 10^6 starts; 400 starts are within ~2
    assert 18.0 < s["minus_J_steps"] < 25.0


def test_start_in_goal():
    pol = np.zeros(100, dtype=int)
    starts = np.array([[0.95, 0.95], [1.0, 0.95], [0.91, 1.0], [0.9, 0.95], [0.95, 0.9]])
    ev = sim.evaluate(pol, 10, starts, max_steps=7)
    assert_array_equal(ev.starts_in_goal, [True, True, True, False, False])
    assert_array_equal(ev.steps[:3], 0)
    assert_array_equal(ev.return_reached[:3], 0.0)
    assert_array_equal(ev.return_left[:3], 0.0)
    assert not ev.capped[:3].any()
    # on the goal's edge (x = 0.9 or y = 0.9 is outside X_f) the agent has to move;
    # always going left from x = 0.9 it walks away and is capped
    assert np.all(ev.steps[3:] >= 1)
    assert ev.steps[3] == 7 and ev.capped[3]


def test_always_left_without_noise_closed_form():
    """sigma = 0: from (0.45, 0.6) on L1 the agent walks left 0.05 a step, then sits on x = 0.

    Penalties 400 (0.1 - d): the start (d = 0) 40, then 20 (d = 0.05), then 0 for ever.
    """
    T = 30
    pol = np.full(100, LEFT)
    ev = sim.evaluate(pol, 10, np.array([[0.45, 0.6], [0.0, 0.5]]), max_steps=T, params=NO_NOISE)
    assert_array_equal(ev.steps, [T, T])
    assert ev.capped.all()
    assert_allclose(ev.return_reached, [-T - 20.0, -T], atol=1e-9)
    assert_allclose(ev.return_left, [-T - 60.0, -T], atol=1e-9)


def test_always_left_is_capped_with_noise():
    """Below the puddle (y <= 0.2) always-left ends stuck on the wall: -T exactly, capped."""
    T = 60
    pol = np.full(100, LEFT)
    xs = np.linspace(0.05, 0.85, 17)
    starts = np.stack([xs, np.full_like(xs, 0.15)], axis=1)
    ev = sim.evaluate(pol, 10, starts, seed=4, max_steps=T)
    assert_array_equal(ev.steps, T)
    assert ev.capped.all() and ev.summary()["capped_runs"] == 17
    assert_array_equal(ev.return_reached, -float(T))
    assert_array_equal(ev.return_left, -float(T))


def test_step_cap_respected(policy10, starts):
    cap = 5
    ev = sim.evaluate(policy10, 10, starts, seed=2, max_steps=cap)
    assert ev.steps.max() == cap
    assert np.all(ev.steps[ev.capped] == cap)
    assert not ev.capped[ev.steps < cap].any()
    assert 0 < (~ev.capped).sum() < ev.n_runs
    far = starts[:, 0] + starts[:, 1] < 1.0         # > 16 steps from the goal
    assert ev.capped[far].all()
    with pytest.raises(ValueError, match="max_steps"):
        sim.evaluate(policy10, 10, starts, max_steps=0)


# ----------------------------------------------------------------------------- screened runs
FIELDS = ("return_reached", "return_left", "steps", "capped", "starts_in_goal")


def test_pilot_indices_are_a_regular_sub_lattice():
    pts = sim.start_points(40)[sim.pilot_indices(40, 4)]
    centres = (4 * np.arange(10) + 2 + 0.5) / 40       # every 4th point, from the 3rd
    assert_allclose(pts, np.stack(np.meshgrid(centres, centres, indexing="xy"), -1).reshape(-1, 2))
    assert_array_equal(sim.pilot_indices(3, 1), np.arange(9))


def test_screened_map_that_finishes_is_evaluate_bit_for_bit(policy10):
    full = sim.evaluate(policy10, 10, sim.start_points(40), seed=5, max_steps=300)
    got = sim.evaluate_screened(policy10, 10, 40, seed=5, max_steps=300, stride=4,
                                max_capped_share=0.0)
    assert full.capped.sum() == 0
    for name in FIELDS:
        assert_array_equal(getattr(got, name), getattr(full, name), err_msg=name)
    assert got.summary() == full.summary()


def test_screened_broken_map_is_the_pilot_of_evaluate():
    """Always left traps most agents at x = 0 until the cap: past the pilot's share of capped
    runs the map is reported from the pilot's 10 x 10 starts, each run as in evaluate."""
    pol = np.full(100, LEFT)
    full = sim.evaluate(pol, 10, sim.start_points(40), seed=9, max_steps=200)
    pilot = sim.pilot_indices(40, 4)
    share = full.capped[pilot].mean()
    assert 0.9 <= share < 1.0                        # the goal's starts end at once
    got = sim.evaluate_screened(pol, 10, 40, seed=9, max_steps=200, stride=4,
                                max_capped_share=share - 1e-9)
    assert got.n_runs == 100
    for name in FIELDS:
        assert_array_equal(getattr(got, name), getattr(full, name)[pilot], err_msg=name)
    # at the share itself the map is not broken: all 1,600 starts, as evaluate
    at = sim.evaluate_screened(pol, 10, 40, seed=9, max_steps=200, stride=4,
                               max_capped_share=share)
    assert at.summary() == full.summary()
    with pytest.raises(ValueError, match="stride"):
        sim.evaluate_screened(pol, 10, 40, stride=41, max_capped_share=0.01)
    with pytest.raises(ValueError, match="max_capped_share"):
        sim.evaluate_screened(pol, 10, 40, stride=4, max_capped_share=1.5)


def test_better_of_maps_runs_only_the_better_fully(policy10):
    """sim.evaluate_better: each map runs the pilot; the lowest pilot -J (ties to the first)
    runs every start, as evaluate does, bit for bit; the others are their pilot's runs."""
    left = np.full(100, LEFT)
    maps = [left, policy10, policy10.copy()]
    pilot = sim.pilot_indices(40, 4)
    full = [sim.evaluate(p, 10, sim.start_points(40), seed=5, max_steps=300) for p in maps]
    better, got = sim.evaluate_better(maps, 10, 40, seed=5, max_steps=300, stride=4,
                                      max_capped_share=0.5)
    assert better == 1                     # the optimal map, tied with its copy: the first
    assert got[1].summary() == full[1].summary()
    for i in (0, 2):
        assert got[i].n_runs == pilot.size
        for name in FIELDS:
            assert_array_equal(getattr(got[i], name), getattr(full[i], name)[pilot], err_msg=name)
    # a broken better keeps its pilot: always left against itself
    better, got = sim.evaluate_better([left, left], 10, 40, seed=5, max_steps=300, stride=4,
                                      max_capped_share=0.01)
    assert better == 0 and [ev.n_runs for ev in got] == [pilot.size, pilot.size]
    with pytest.raises(ValueError, match="no maps"):
        sim.evaluate_better([], 10, 40, stride=4, max_capped_share=0.01)


def test_deterministic_path_to_goal():
    """sigma = 0, always up then right along the top: a hand-countable path."""
    n = 10
    iy, ix = np.divmod(np.arange(n * n), n)
    pol = np.where(iy == n - 1, RIGHT, UP)
    ev = sim.evaluate(pol, n, np.array([[0.52, 0.02]]), params=NO_NOISE, max_steps=1000)
    # up: y 0.02 -> 0.07 ... -> 0.92 (18 steps, cell row 9 from y >= 0.9); then right:
    # x 0.52 -> 0.57 ... -> 0.92 (8 steps) and the goal is x > 0.9 and y > 0.9
    assert ev.steps[0] == 26 and not ev.capped[0]
    path_y = 0.02 + 0.05 * np.arange(1, 19)
    path_x = 0.52 + 0.05 * np.arange(1, 9)
    pen = (ref_penalty(np.full(18, 0.52), path_y).sum()
           + ref_penalty(path_x, np.full(8, 0.92)).sum())
    assert pen > 0  # it crosses the puddle around L1 (x = 0.45) and L2's end
    assert ev.return_reached[0] == pytest.approx(-26 - pen, abs=1e-9)


@pytest.mark.parametrize("action, start, axis", [(UP, (0.45, 0.5), 0), (RIGHT, (0.2, 0.75), 1)])
def test_step_noise_is_gaussian_sigma_001(action, start, axis):
    """One step from a point on L1 (L2): the penalty of the point reached is 40 - 4 |e| with e
    the N(0, 1) noise across the segment, so the returns recover |e| exactly."""
    K = 20000
    pol = np.full(100, action)
    starts = np.tile(start, (K, 1))
    ev = sim.evaluate(pol, 10, starts, seed=99, max_steps=1)
    abs_e = (ev.return_reached + 41.0) / 4.0
    assert np.all(abs_e >= 0) and np.all(abs_e < 10)
    # mean |e| = sqrt(2 / pi) for sigma = 0.01
    se = np.sqrt((1 - 2 / np.pi) / K)
    assert abs(abs_e.mean() - np.sqrt(2 / np.pi)) < 5 * se
    assert stats.kstest(abs_e, "halfnorm").pvalue > 1e-3
    # the start point's own penalty is 40 (it is on the segment)
    assert_allclose(ev.return_left, -41.0)


def test_bad_maps_refused():
    with pytest.raises(ValueError, match="n\\*n = 100"):
        sim.evaluate(np.zeros(99, dtype=int), 10, np.array([[0.5, 0.5]]))
    with pytest.raises(ValueError, match=r"policy\[3\] = 4"):
        sim.evaluate(np.r_[0, 0, 0, 4, np.zeros(96, dtype=int)], 10, np.array([[0.5, 0.5]]))
    with pytest.raises(ValueError, match="starts"):
        sim.evaluate(np.zeros(100, dtype=int), 10, np.zeros((3, 3)))


def test_trajectory(policy10):
    path = sim.trajectory(policy10, 10, (0.05, 0.55), seed=0)
    assert_array_equal(path[0], [0.05, 0.55])
    assert path[-1, 0] > 0.9 and path[-1, 1] > 0.9
    assert np.all((path >= 0) & (path <= 1))
    assert np.all(~((path[:-1, 0] > 0.9) & (path[:-1, 1] > 0.9)))
    assert np.all(np.hypot(*np.diff(path, axis=0).T) < 0.05 + 6 * 0.01 * np.sqrt(2))
    assert_array_equal(path, sim.trajectory(policy10, 10, (0.05, 0.55), seed=0))
    capped = sim.trajectory(np.zeros(100, dtype=int), 10, (0.5, 0.1), max_steps=12)
    assert capped.shape == (13, 2)
