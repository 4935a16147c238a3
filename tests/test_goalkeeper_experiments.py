"""The goalkeeper's simulator (outcomes and penalties of hand-made trials) and its chain of
experiments on the coarse grid: tables, value iteration, Table C.2, Fig. C.4-C.6, the
evaluation and the compression table."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vqmdp import store
from vqmdp.experiments import goalkeeper as eg
from vqmdp.experiments import goalkeeper_vq as egv
from vqmdp.sim import goalkeeper as sim
from vqmdp.tasks import goalkeeper as tg

THESIS = tg.GRIDS["thesis"]


def _trial(start, action, max_steps=1):
    policy = np.full(THESIS.n_states, THESIS.actions.index(action))
    return sim.run(policy, THESIS, np.array([start], dtype=float), max_steps)


def test_simulated_outcomes_and_penalties():
    nan = np.nan
    # at home without a ball: final (i) at once, its value -15
    tr = _trial([2250.0, 0.0, 180.0, nan, nan], "Forward")
    assert sim.OUTCOMES[tr.outcome[0]] == "i" and tr.steps[0] == 0 and tr.cost[0] == 15.0
    # facing away from the goal at the area's edge: one step leaves S, 1 + 250
    tr = _trial([1050.0, 0.0, 180.0, nan, nan], "Forward")
    assert sim.OUTCOMES[tr.outcome[0]] == "out" and tr.steps[0] == 1 and tr.cost[0] == 251.0
    # no ball, in front of the goal looking sideways: 1 + 5 (x' < 2100, |phi'_G| > 30)
    tr = _trial([1250.0, 0.0, 90.0, nan, nan], "Forward")
    assert sim.OUTCOMES[tr.outcome[0]] == "timeout" and tr.cost[0] == 6.0
    # on the goal line facing the field, the ball at phi = 85: turning right loses it,
    # 1 + 5 (x' >= 2100: no own-goal penalty)
    t = np.radians(180.0 + 85.0)
    ball = (2150.0 + 500.0 * np.cos(t), 500.0 + 500.0 * np.sin(t))
    tr = _trial([2150.0, 500.0, 180.0, *ball], "TurnRight")
    assert sim.OUTCOMES[tr.outcome[0]] == "timeout" and tr.cost[0] == 6.0


def test_random_starts_are_non_final_states_of_their_set():
    kinds = tg.final_kinds(THESIS)
    edges = THESIS.edges()
    for start_set in sim.START_SETS:
        starts = sim.random_starts(THESIS, 200, start_set, 3, kinds)
        cells = np.array([tg.state_of_ball(*edges, *row) for row in starts])
        assert np.all(cells >= 0) and not kinds[cells].any()
        if start_set == "invisible":
            assert np.all(cells >= THESIS.n_visible) and np.isnan(starts[:, 3]).all()


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("goalkeeper")
    tables, vi = tmp / "tables.zarr", tmp / "vi.zarr"
    eg.build_tables("coarse", "distinct", tables, tmp / "robot.csv", tmp / "ball.csv", 4000,
                    2000, 0.01, 0)
    eg.value_iterate(tables, vi, "zero", 3000, checkpoint_every_seconds=1e9)
    return tmp, tables, vi


def test_chain_on_the_coarse_grid(chain):
    tmp, tables, vi = chain
    attrs = store.read_attrs(tables)
    assert attrs["final_states"] == {"i": 4, "ii": 24, "iii": 51}
    assert attrs["n_states"] == 1080 and attrs["lost_rows"] > 0
    t = eg.tableC_2(tables, vi, tmp / "tableC_2.csv")
    assert t["thesis_time_s"].iloc[1] == 40.7 and t["sweeps"].iloc[-1] > 1
    deltas = eg.figC_4(vi, tmp / "figC_4.csv", tmp / "times.csv")["delta_steps"]
    assert deltas.iloc[-1] == 0 and (deltas.iloc[:-1] > 0).all()
    ev = eg.evaluate(vi, tmp / "evaluation.csv", 200, 200, 0)
    rates = ev[[f"rate_{k}" for k in sim.OUTCOMES]].sum(axis=1)
    np.testing.assert_allclose(rates, 1.0)
    # without a ball the map goes home: every invisible start ends in (i)
    assert ev.set_index("starts").loc["invisible", "rate_i"] == 1.0
    eg.figures(vi, tmp / "c4.png", tmp / "c5.png", tmp / "c6.png", 200)
    assert all((tmp / f).stat().st_size > 10_000 for f in ("c4.png", "c5.png", "c6.png"))


def test_compression_table(chain):
    tmp, tables, vi = chain
    df = egv.compress(tables, vi, tmp / "compression.csv", tmp / "blockings.csv", 3, 4, 50, 1,
                      200, 200, 0)
    ranked = pd.read_csv(tmp / "blockings.csv")
    assert ranked["entropy"].is_monotonic_increasing
    assert set(df["blocking"]) == {"uncompressed", ranked["blocking"].iloc[0]}
    assert df["chosen"].sum() <= 1
    chosen = df[df["chosen"]]
    if len(chosen):
        row = chosen.iloc[0]
        assert row["max_rate_change"] <= 0.01 and row["size_bits"] < df["size_bits"].iloc[0]
        smaller = df[(df["size_bits"] < row["size_bits"]) & (df["blocking"] != "uncompressed")]
        assert (smaller["max_rate_change"] > 0.01).all()
