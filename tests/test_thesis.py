"""End to end against the thesis's numbers: -J of the uncompressed maps (Table 4.2, Fig. 2.13).

The whole chain runs as config.yaml sets it up (eta 1e-7, renormalised, 10 x 10 reward points,
value iteration to 1e-6, 10^6 starts, seed 20040, cap 1000). Each n takes one to two seconds.
"""
from __future__ import annotations

import pytest

from conftest import ref_penalty
from vqmdp import dp
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle

# Table 4.2, "uncompressed" column: -J [step] of the state-action maps of Fig. 2.10
THESIS_MINUS_J = {10: 21.29, 20: 20.87, 40: 20.51, 100: 20.35, 200: 20.30}
TOL = 0.06   # the 10^6 runs' standard error is ~0.012; differences of wall model are ~0.04


@pytest.fixture(scope="module")
def start_penalty():
    pts = sim.start_points(1000)
    return ref_penalty(pts[:, 0], pts[:, 1])


@pytest.mark.parametrize("n", [10, 20, 40, 100, 200])
def test_minus_J_reproduces_table_4_2(n, start_penalty):
    model = puddle.build_model(n, eta=1e-7, renormalise=True, reward_points_per_axis=10)
    res = dp.value_iteration(model, theta=1e-6, max_sweeps=100_000)
    assert res.converged
    ev = sim.evaluate(res.policy, n, seed=20040, max_steps=1000)
    s = ev.summary()
    assert s["n_runs"] == 10 ** 6
    assert s["capped_runs"] == 0
    assert s["starts_in_goal"] == 100 * 100          # (m - 0.5)/1000 > 0.9 for m > 900
    assert s["minus_J_stderr"] < 0.02
    assert s["minus_J_steps"] == pytest.approx(THESIS_MINUS_J[n], abs=TOL)
    # the other convention adds the mean start penalty (NOTES: ~3.4 steps, 18 % in the puddle)
    assert (s["minus_J_steps_penalty_left"] - s["minus_J_steps"]
            == pytest.approx(start_penalty.mean(), abs=1e-9))
    assert 3.2 < start_penalty.mean() < 3.6
    assert 0.16 < (start_penalty > 0).mean() < 0.20


def test_finer_maps_are_better():
    """Fig. 2.13: the more memory (N), the better -J, asymptotically."""
    values = []
    for n in (10, 40):
        res = dp.value_iteration(puddle.build_model(n), theta=1e-6)
        values.append(sim.evaluate(res.policy, n, sim.start_points(300), seed=1).summary()
                      ["minus_J_steps"])
    assert values[1] < values[0] - 0.4
