"""The continuous simulator skips runs of steps in which an agent on a wall stays put
(Fig. 2.7): it draws their number and the first moving step's noise instead of simulating
each. These tests check it against plain step-by-step simulation."""
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import stats

from vqmdp.sim import puddle as sim
from vqmdp.sim.puddle import _norm_ppf
from vqmdp.tasks import puddle

UP, RIGHT, LEFT = 3, 1, 0


def naive_runs(policy, n, start, runs, max_steps, seed):
    """Step-by-step simulation with numpy's generator: returns (steps, return_reached)."""
    rng = np.random.default_rng(seed)
    u = puddle.CONTROLS
    steps = np.empty(runs, dtype=np.int64)
    returns = np.empty(runs)
    for k in range(runs):
        x, y = start
        t, acc = 0, 0.0
        while t < max_steps and not (x > 0.9 and y > 0.9):
            a = policy[min(n - 1, int(y * n)) * n + min(n - 1, int(x * n))]
            ex, ey = rng.standard_normal(2)
            x, y = sim.wall_step(x, y, x + u[a, 0] + 0.01 * ex, y + u[a, 1] + 0.01 * ey)
            acc += -1.0 - puddle.puddle_penalty(x, y, 0.1, 400.0)
            t += 1
        steps[k], returns[k] = t, acc
    return steps, returns


@pytest.mark.parametrize("start, action", [((1.0, 0.2), UP), ((0.0, 0.1), UP), ((0.6, 0.0), RIGHT)])
def test_stays_on_a_wall_match_step_by_step(start, action):
    """On a wall with a step along it, half the steps stay put; the skip must not change the
    distribution of steps to the goal or of the return."""
    n, runs, cap = 10, 4000, 400
    policy = np.full(n * n, action)
    policy[(np.arange(n * n) % n) == n - 1] = UP   # right column: up to the goal
    policy[(np.arange(n * n) // n) == n - 1] = RIGHT  # top row: right to the goal
    fast = sim.evaluate(policy, n, np.tile(start, (runs, 1)), seed=3, max_steps=cap)
    steps, returns = naive_runs(policy, n, start, runs, cap, seed=4)
    assert stats.ks_2samp(fast.steps, steps).pvalue > 1e-3
    se = np.hypot(fast.steps.std(), steps.std()) / np.sqrt(runs)
    assert abs(fast.steps.mean() - steps.mean()) < 4 * se
    se = np.hypot(fast.return_reached.std(), returns.std()) / np.sqrt(runs)
    assert abs(fast.return_reached.mean() - returns.mean()) < 4 * se


def test_pushing_into_a_wall_is_capped_exactly():
    """Stepping right on the right wall leaves only with noise below -5 sigma: a run of 1000
    steps stays with probability (1 - 2.9e-7)^1000 > 0.999, and pays -1 a step."""
    policy = np.full(100, RIGHT)
    starts = np.tile([1.0, 0.5], (2000, 1))
    ev = sim.evaluate(policy, 10, starts, seed=1, max_steps=1000)
    assert ev.capped.sum() >= 1990
    assert_allclose(np.median(ev.return_reached), -1000.0)


def test_visits_count_every_stay():
    policy = np.full(100, RIGHT)
    counts = sim.visit_counts(policy, 10, np.array([[1.0, 0.5]]), seed=1, max_steps=50,
                              cells_per_axis=10)
    assert counts.sum() == 51  # the start and 50 steps, all in the cell (ix, iy) = (9, 5)
    assert counts[5 * 10 + 9] == 51


@pytest.mark.parametrize("p", [1e-300, 1e-12, 2.9e-7, 0.02, 0.3, 0.5, 0.77, 0.98, 1 - 1e-9])
def test_inverse_normal_cdf(p):
    # the upper tail goes through 1 - p, so it keeps only ~1e-9 of relative accuracy
    assert_allclose(_norm_ppf(p), stats.norm.ppf(p), rtol=1e-12 if p < 0.98 else 1e-8, atol=1e-12)
