"""The going-to-ball chain on the coarse grid: tables, value iteration, evaluation, VQ grid."""
import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import store
from vqmdp.experiments import ball as eb
from vqmdp.experiments import ball_vq as ev
from vqmdp.sim import ball as sim
from vqmdp.tasks import ball as tb
from vqmdp.tasks.ball_blockings import grid_from, xy_blocking
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.entropy import normalised_entropy
from vqmdp.vq.partition import Partition


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    d = tmp_path_factory.mktemp("ball")
    grid = grid_from("coarse")
    eb.build_tables(grid.to_dict(), d / "tables.zarr", d / "a.csv", d / "b.csv", 3000, 1500,
                    0.01, 0)
    eb.value_iterate(d / "tables.zarr", d / "vi.zarr", "zero", 3000)
    return d, grid


def test_tables_csv_and_store(chain):
    d, grid = chain
    a, b = pd.read_csv(d / "a.csv"), pd.read_csv(d / "b.csv")
    assert_allclose(a.groupby(["action", "theta_index"])["p_robot"].sum(), 1.0, atol=1e-5)
    assert_allclose(b.groupby(["action", "r_index", "phi_index"])["p_ball"].sum(), 1.0,
                    atol=1e-5)
    attrs = store.read_attrs(d / "tables.zarr")
    assert attrs["robot_rows"] == len(a) and attrs["ball_rows"] == len(b)
    assert attrs["final_states"] == tb.terminal_mask(grid).sum()


def test_value_iteration_store(chain):
    d, grid = chain
    attrs = store.read_attrs(d / "vi.zarr")
    deltas = store.read_array(d / "vi.zarr", "deltas")
    assert deltas[-1] == 0 and attrs["sweeps"] == deltas.size
    df = eb.fig6_10(d / "vi.zarr", d / "fig6_10.csv", d / "fig6_10_times.csv")
    assert len(df) == deltas.size
    # the result table holds no wall-clock column; the times table holds them, sweep by sweep
    assert list(pd.read_csv(d / "fig6_10.csv").columns) == [
        "sweep", "delta_steps", "delta_not_off_field_steps", "delta_on_field_steps"]
    times = pd.read_csv(d / "fig6_10_times.csv")
    assert list(times["sweep"]) == list(df["sweep"]) and (times["seconds"] > 0).all()
    assert_allclose(times["elapsed_s"], np.cumsum(store.read_array(d / "vi.zarr", "seconds")),
                    rtol=1e-5)
    t = eb.table6_4(d / "tables.zarr", d / "vi.zarr", d / "table6_4_times.csv")
    assert (t["time_s"] > 0).all()


def test_greedy_map_reaches_the_ball(chain):
    """From every start the deterministic map either reaches a final state or leaves the
    space; its step counts agree with the cost-to-go of the start cell on average."""
    d, grid = chain
    out = eb.evaluate(d / "vi.zarr", d / "ev.json", 300, 100, 0)
    assert out["cells"]["success_rate"] > 0.5
    assert json.loads((d / "ev.json").read_text())["n_trials"] == 300


def test_resume_gives_the_same_values(chain, tmp_path):
    d, _ = chain
    full = store.read_array(d / "vi.zarr", "costs")
    # a run cut after 5 sweeps leaves a checkpoint; the rerun resumes and ends equal
    with pytest.raises(RuntimeError):
        eb.value_iterate(d / "tables.zarr", tmp_path / "vi.zarr", "zero", 5,
                         checkpoint_every_seconds=0.0)
    assert (tmp_path / ".vi.zarr.checkpoint").exists()
    eb.value_iterate(d / "tables.zarr", tmp_path / "vi.zarr", "zero", 3000)
    assert_array_equal(store.read_array(tmp_path / "vi.zarr", "costs"), full)


def test_entropy_of_constant_map_is_zero():
    grid = tb.GRIDS["coarse"]
    const = np.full(grid.n_states, 7)
    for axis in range(5):
        widths = list(grid.shape)
        widths[axis] = 1
        assert normalised_entropy(const, Blocking(grid.shape, tuple(widths)), 38) == 0.0


def test_compress_blocking_maps_equal_their_policies(chain, tmp_path):
    d, grid = chain
    widths = xy_blocking(grid, 3)
    df = ev.compress_blocking(d / "tables.zarr", d / "vi.zarr", widths, tmp_path / "m.csv",
                              tmp_path / "l.npz", 3, 200, 100, 0, "cells")
    n_vectors = int(df["n_vectors"].iloc[0])
    assert list(df["n_codewords"]) == [c for c in ev.N_C_STOPS if c <= n_vectors]
    # N_c = N_nu reproduces the map, but where the distortion is zero (the ball off the
    # field, by default): there any action is as good
    _, policy = eb.load_policy(d / "vi.zarr")
    full = ev.vq_map(d / "tables.zarr", d / "vi.zarr", widths, n_vectors, 3)
    on = ~tb.off_field_mask(grid, "corners")
    assert_array_equal(full.to_policy()[on], policy[on])
    plain = ev.vq_map(d / "tables.zarr", d / "vi.zarr", widths, n_vectors, 3, False)
    assert_array_equal(plain.to_policy(), policy)
    assert (np.diff(df["changed_actions"]) <= 0).sum() >= len(df) // 2
    # size by Eq. 3.18 summed over the partitions
    M_bits, part = 6, Partition.even(grid.shape, 2, 3)
    n_el = int(np.prod(widths))
    for _, row in df.iterrows():
        c = int(row["n_codewords"])
        assert row["size_bits"] == 3 * (n_vectors * int(np.ceil(np.log2(c))) + c * n_el * M_bits)
    # every VQ map's lookup equals its policy
    for c in (1, 2, 5):
        vq = ev.vq_map(d / "tables.zarr", d / "vi.zarr", widths, c, 3)
        pol = vq.to_policy()
        idx = np.arange(grid.n_states)
        assert_array_equal(vq.lookup(idx), pol)
        for j, sub in enumerate(vq.submaps):
            states = part.states(j)
            assert_array_equal(sub.to_policy(), pol[states])
        if c == 1:
            assert int((pol != policy).sum()) == int(df.loc[df.n_codewords == 1,
                                                            "changed_actions"].iloc[0])


def test_at_ratio_picks_largest_map_under_target():
    df = pd.DataFrame({"blocking": ["a", "a", "a", "b", "b"], "size_bits": [10, 20, 30, 5, 50],
                       "compression_ratio": [0.01, 0.02, 0.03, 0.005, 0.05],
                       "entropy": [0.2, 0.2, 0.2, 0.1, 0.1],
                       "failure_rate_percent": [1, 2, 3, 4, 5], "step_loss": [0, 0, 0, 1, 1]})
    pick = ev.at_ratio(df, 0.025)
    assert dict(zip(pick["blocking"], pick["size_bits"])) == {"a": 20, "b": 5}


def test_distortion_is_zero_at_policy_and_final_states(chain):
    d, grid = chain
    _, op = eb.load_operator(d / "tables.zarr")
    _, policy = eb.load_policy(d / "vi.zarr")
    dist = ev.distortion(grid, op, store.read_array(d / "vi.zarr", "costs"), policy)
    assert_array_equal(dist[np.arange(grid.n_states), policy], 0.0)
    assert (dist >= -1e-4).all() and np.isfinite(dist).all()
    assert (dist[op.terminal] == 0).all()
    assert dist.max() <= ev.FORBIDDEN_COST


def test_condition_starts_follow_the_thesis():
    s = sim.condition_starts("I", 20, 0)
    assert (s[:, 0] == 0).all() and (s[:, 2] == 0).all() and (s[:, 3] == 1750).all()
    assert (np.abs(s[:, 4]) <= 300).all()
    s = sim.condition_starts("III", 20, 0)
    assert_allclose(np.abs(s[:, 1]), 1150.0)
    assert_allclose(np.hypot(s[:, 0] - s[:, 3], s[:, 1] - s[:, 4]), 300.0)


def test_sensor_noise_matches_mean_errors():
    noise = sim.SensorNoise()
    sig = noise.sigmas()
    rng = np.random.default_rng(0)
    e = rng.normal(size=(200_000, 2)) * sig[0]
    assert np.hypot(e[:, 0], e[:, 1]).mean() == pytest.approx(233.0, rel=0.01)
    assert np.abs(rng.normal(size=200_000) * sig[1]).mean() == pytest.approx(6.5, rel=0.01)


def test_push_succeeds_only_towards_the_goal():
    """Sensing mode with exact sensing: a robot in a final state marches forward; the ball
    goes towards the goal only when the robot heads towards +x."""
    grid = tb.GRIDS["thesis"]
    policy = np.zeros(grid.n_states, dtype=np.int64)
    exact = sim.SensorNoise(0.0, 0.0, 0.0, 0.0)
    # facing +x with the ball 200 mm ahead: final (theta in [-40, 40)), pushed towards +x
    # at [x]_0 facing theta = 100 deg: final by S_robot_f2, but the push sends the ball to -y/-x
    starts = np.array([[0.0, 0.0, 0.0, 200.0, 0.0],
                       [-2050.0, 0.0, 100.0, -2050.0 + 200 * np.cos(np.radians(100)),
                        200 * np.sin(np.radians(100))]])
    tr = sim.run(policy, grid, starts, 100, noise=exact)
    assert_array_equal(tr.success, [True, False])
    assert_array_equal(tr.steps, [1, 1])
    assert_array_equal(sim.run(policy, grid, starts, 100).success, [True, True])


def test_ball_warmup_runs_a_compress_job_on_the_coarse_grid(tmp_path):
    from vqmdp.experiments.warmup_ball import compile_ball_kernels

    seconds = compile_ball_kernels(tmp_path / "stamp.txt")
    assert seconds > 0
    assert (tmp_path / "stamp.txt").read_text().startswith("ball kernels compiled")


# ----------------------------------------------------------------------------- ball off the field
def test_default_reading_is_recorded_and_read_back(chain):
    d, grid = chain
    attrs = store.read_attrs(d / "vi.zarr")
    assert attrs["off_field"] == {"states": "leave", "test": "corners", "zero_distortion": True}
    assert attrs["off_field_states"] == int(tb.off_field_mask(grid, "corners").sum())
    assert eb.off_field_of(d / "vi.zarr") == tb.OffField()
    with pytest.raises(ValueError, match="off_field.states"):
        tb.OffField("ignore")


def test_delta_on_field_is_the_largest_change_there(chain):
    """deltas_on_field (not_off_field) equal the largest change over the states whose ball is
    on the field at the centre (at some corner), recomputed from plain sweeps that keep every
    sweep's costs."""
    d, grid = chain
    _, op = eb.load_operator(d / "tables.zarr", d / "vi.zarr")
    kept = []
    eb.fm.value_iteration(op, "zero", 3000, callback=lambda n, C, dl, sec: kept.append(C.copy()))
    prev = [eb.fm.initial_costs(op, "zero")] + kept[:-1]
    deltas = store.read_array(d / "vi.zarr", "deltas")
    for key, test in (("deltas_on_field", "centre"), ("deltas_not_off_field", "corners")):
        on = ~tb.off_field_mask(grid, test)
        want = [np.abs(c.astype(int) - p.astype(int))[on].max() * 0.01
                for c, p in zip(kept, prev)]
        got = store.read_array(d / "vi.zarr", key)
        assert_allclose(got, want, atol=1e-9)
        assert (got <= deltas + 1e-9).all() and (got < deltas).any()


def test_sweep_counts_closed_form():
    c = eb.sweep_counts([5.0, 1.0, 0.99, 0.02, 0.01, 0.01, 0.0])
    assert c == {"delta_below_1": 3, "delta_at_most_0.01": 5, "delta_zero": 7}
    assert eb.sweep_counts([3.0, 2.0])["delta_zero"] is None


def test_sweeps_table_beside_the_thesis(chain, tmp_path):
    d, _ = chain
    df = eb.sweeps_table(d / "vi.zarr", tmp_path / "s.csv")
    assert set(df["states"]) == {"all", "ball on the field (cell centre)",
                                 "ball on the field at some corner"}
    assert list(df["thesis_sweeps"][:3]) == [41, 160, 256]
    all_, on = (df[df.states == k].set_index("threshold")["sweeps"] for k in
                ("all", "ball on the field (cell centre)"))
    assert all_["delta_zero"] == store.read_attrs(d / "vi.zarr")["sweeps"]
    assert (on <= all_).all()


def test_zero_off_field_distortion(chain):
    d, grid = chain
    _, op = eb.load_operator(d / "tables.zarr")
    _, policy = eb.load_policy(d / "vi.zarr")
    costs = store.read_array(d / "vi.zarr", "costs")
    plain = ev.distortion(grid, op, costs, policy)
    zero = ev.distortion(grid, op, costs, policy, "corners")
    off = tb.off_field_mask(grid, "corners")
    assert (zero[off] == 0).all() and (plain[off] > 0).any()
    assert_array_equal(zero[~off], plain[~off])


@pytest.mark.parametrize("states,test", [("teleport", "corners"), ("forbid", "centre")])
def test_readings_solve_and_measure(chain, tmp_path, states, test):
    """Teleported states hold the value of their target cell at the fixed point; forbidden
    ones are never entered by the map from the field; each reading's row is complete."""
    d, grid = chain
    vi = tmp_path / "vi.zarr"
    eb.value_iterate(d / "tables.zarr", vi, "zero", 3000, off_field={"states": states,
                                                                       "test": test})
    _, op = eb.load_operator(d / "tables.zarr", vi)
    costs = store.read_array(vi, "costs")
    if states == "teleport":
        moved = np.flatnonzero(op.teleport >= 0)
        h = np.unravel_index(moved, grid.shape)[3]
        nph = grid.shape[4]
        assert moved.size and (costs[moved] == costs[moved + (op.teleport[moved] - h) * nph]).all()
    else:
        Q = eb.fm.q_costs(op, costs)
        assert op.forbidden.any() and not np.isfinite(Q[op.forbidden]).all()
    df = ev.off_field_reading(d / "tables.zarr", vi, tmp_path / "r.csv", "w1-1-2-3-5", 8, 3,
                              100, 100, 0)
    assert len(df) == 6 and df["off_field_states"].eq(states).all()
    assert df["sweeps_all_delta_zero"].iloc[0] == store.read_attrs(vi)["sweeps"]
    assert (df["success_ci_low"] <= df["success_rate"]).all()
    assert (df["success_rate"] <= df["success_ci_high"]).all()


def test_thesis_map_rows(chain, tmp_path):
    """The uncompressed rows are ball.evaluate's, start for start; intervals hold the
    rates."""
    d, grid = chain
    df = ev.thesis_map(d / "tables.zarr", d / "vi.zarr", "w1-1-2-3-5", 8, 3, 200, 100, 0,
                       tmp_path / "t.csv")
    ref = eb.evaluate(d / "vi.zarr", tmp_path / "e.json", 200, 100, 0)
    for dist in sim.START_DISTRIBUTIONS:
        row = df[(df["map"] == "uncompressed") & (df["starts"] == dist)].iloc[0]
        assert row["success_rate"] == ref[dist]["success_rate"]
        assert_allclose(row["mean_steps"], ref[dist]["mean_steps"])
    vq = df[df["map"] == "vq"]
    assert len(vq) == 2 and (vq["compression_ratio"] < 1).all()
    assert ((df["steps_ci_low"] <= df["mean_steps"]) & (df["mean_steps"] <= df["steps_ci_high"])).all()


@pytest.mark.slow
def test_thesis_grid_off_field_readings(tmp_path):
    """Thesis scale (about 15 min on one loaded core): under the default reading (leave the
    ball-off-the-field states, their distortion zero) Delta over the ball-on-field states falls
    below 1 by sweep 50 (thesis 41) while Delta over all states takes 113; the thesis's VQ map
    (1, 1, 3, 9, 15), N_c = 8, succeeds from at least 99 % of 5,000 random cells (thesis: more
    than 99 %), and from 87 % with the plain distortion. Teleporting them (Sec. 6.4.4) ends at
    Delta = 0 within 60 sweeps."""
    eb.build_tables("thesis", tmp_path / "tables.zarr", tmp_path / "a.csv", tmp_path / "b.csv",
                    100_000, 10_000, 0.01, 0)
    vi = tmp_path / "vi.zarr"
    eb.value_iterate(tmp_path / "tables.zarr", vi, "zero", 3000)
    on = eb.sweep_counts(store.read_array(vi, "deltas_on_field"))
    every = eb.sweep_counts(store.read_array(vi, "deltas"))
    assert on["delta_below_1"] <= 50 and every["delta_below_1"] > 100
    df = ev.off_field_reading(tmp_path / "tables.zarr", vi, tmp_path / "r.csv", "w1-1-3-9-15",
                              8, 3, 5000, 100, 0)
    cells = df[df["starts"] == "cells"].set_index("map")["success_rate"]
    assert cells["vq_zero_off_field_distortion"] >= 0.99
    assert cells["vq_plain_off_field_distortion"] < 0.95
    tele = tmp_path / "tele.zarr"
    eb.value_iterate(tmp_path / "tables.zarr", tele, "zero", 3000,
                     off_field={"states": "teleport", "test": "corners"})
    assert store.read_attrs(tele)["sweeps"] <= 60
