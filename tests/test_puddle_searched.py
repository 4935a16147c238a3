"""The map search's kinds on the puddle world in the simulator (experiments.puddle_searched):
on the 10 x 10 map, every row run from every start is its stored policy's run, the sizes are
Eq. 3.35's, and a candidate left at its screen is far from the map or beaten by a smaller one."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vqmdp import store
from vqmdp.experiments import puddle as P
from vqmdp.experiments import puddle_searched as S
from vqmdp.sim import puddle as sim
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.vqmap import vq_size_bits

EVAL = {"starts_per_axis": 40, "seed": 3, "max_steps": 400}


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    d = tmp_path_factory.mktemp("searched10")
    P.transitions(10, d / "mdp.zarr", 1e-7, True, 4)
    P.value_iterate(d / "mdp.zarr", d / "vi.zarr", 1e-6, 100000, "ascending")
    table = S.searched_maps(d / "vi.zarr", d / "s.zarr", d / "s.csv", d / "screened.csv",
                            [1, 2, 3, 4], [2, 5, 10], lloyd_max_iterations=20, vqvi_sweeps=10,
                            top_blockings=3, full_up_to=0, **EVAL)
    policy = store.read_array(d / "vi.zarr", "policy").astype(np.int64)
    return d, table, pd.read_csv(d / "screened.csv"), policy


def test_rows_run_from_every_start_are_their_policies_runs(searched):
    d, table, screened, _ = searched
    arrays, attrs = store.read_store(d / "s.zarr")
    assert len(table) == int(screened["run_from_every_start"].sum()) == len(attrs["rows"])
    assert set(table["kind"]) <= set(S.ROW_KIND.values())
    assert {"searched_vq", "partitioned_vq", "kdtree_vi"} <= set(screened["kind"])
    run = screened.index[screened["run_from_every_start"]]
    for i, (_, row) in zip(run, table.iterrows()):
        ev = sim.evaluate(arrays[f"policy_{i}"], 10, sim.start_points(40), seed=3,
                          max_steps=400).summary()
        assert row["minus_J_steps"] == pytest.approx(ev["minus_J_steps"], abs=1e-12)
        assert row["n_runs"] == 1600


def test_vq_sizes_are_eq_3_35(searched):
    _, _, screened, _ = searched
    vq = screened[screened["kind"] == "searched_vq"]
    assert len(vq)
    for _, r in vq.iterrows():
        widths, c = r["parameter"].split(" N_c=")
        b = Blocking((10, 10), tuple(int(w) for w in widths.split("-")))
        assert r["size_bits"] == vq_size_bits(b, int(c), 4)


def test_a_candidate_left_at_a_screen_is_far_or_beaten_by_a_smaller_one(searched):
    d, _, screened, policy = searched
    first = S.screen_lattices(40)[0]
    plain = sim.evaluate(policy, 10, sim.start_points(first), seed=3, max_steps=400).summary()
    s = screened.reset_index(drop=True)
    assert s["size_bits"].is_monotonic_increasing
    assert (s["screens_run"] == 2).any() and (s["screens_run"] == 1).any()
    for i, r in s[~s["run_from_every_start"]].iterrows():
        k = int(r["screens_run"])
        col = f"screen{k}_minus_J_steps"
        far = k == 1 and r[col] > plain["minus_J_steps"] + S.SCREEN_STEPS
        earlier = s.iloc[:i][s.iloc[:i]["screens_run"] >= k]
        beaten = np.any(earlier[col] < r[col] - S.SCREEN_SLACKS[k - 1])
        assert far or bool(beaten), r.to_dict()
    # a row run from every start passed both screens
    assert (s[s["run_from_every_start"]]["screens_run"] == 2).all()


def test_dominated_by_hand():
    assert S.dominated(10, 21.0, [5, 12], [20.85, 19.0], 0.1)        # smaller, 0.15 better
    assert not S.dominated(10, 21.0, [5, 12], [20.95, 19.0], 0.1)    # 0.05: within the slack
    assert not S.dominated(10, 21.0, [11, 12], [20.0, 19.0], 0.1)    # better but larger
    assert not S.dominated(10, 21.0, [], [], 0.1)
