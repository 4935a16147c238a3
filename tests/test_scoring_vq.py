"""Compressing the 8-D scoring map (``experiments.scoring_vq``, Sec. 6.5): Eq. 6.21-6.23, the
distortions recomputed per vector, and the out-of-core Lloyd on the coarse grid's map against
the in-memory ``lloyd`` on the materialised distortions, bit for bit, killed or not."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_array_equal

from conftest import scoring_coarse_vi8
from vqmdp import store
from vqmdp.experiments import scoring as es
from vqmdp.experiments import scoring_vq as sv
from vqmdp.experiments.acrobot_vq import doubling_codebooks
from vqmdp.tasks import scoring as ts
from vqmdp.vq import distortion as vqd
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.vqmap import VQMap, max_codewords, vq_size_bits

ROOT = Path(__file__).resolve().parent.parent
THESIS = ts.GRIDS["thesis"]
N_C = 16


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    """The coarse grid's tables and its 8-D map (sweeps to Delta <= 5 steps)."""
    tables, vi8 = scoring_coarse_vi8(tmp_path_factory)   # shared: read only
    return tmp_path_factory.mktemp("scoring_vq"), tables, vi8


def materialised(vi8, tables, measure):
    grid, source = sv.open_source(vi8, tables, measure)
    table = np.empty((source.n_vectors, source.n_elements, source.n_actions), np.int32)
    for g in range(source.n_groups):
        table[source.group_vectors(g)] = source.distortions(g)
    return grid, source, table


@pytest.fixture(scope="module")
def split_run(coarse):
    tmp, tables, vi8 = coarse
    man = sv.compress8(vi8, tables, tmp / "vq", tmp / "split.json", n_codewords=N_C,
                       start="split", max_iterations=40, checkpoint_seconds=1e9)
    return man


def test_eq_6_22_sizes_and_the_10_mb_limit():
    blocking = sv.blocking8(THESIS)
    assert (blocking.n_vectors, blocking.n_elements) == (15_876, 38_475)
    assert vq_size_bits(blocking, 256, ts.N_JOINT) == 69_074_208            # Eq. 6.23
    assert round(69_074_208 / 8 / 2**20, 2) == 8.23
    assert max_codewords(blocking, ts.N_JOINT, sv.MEMORY_LIMIT_BITS) == 310
    assert vq_size_bits(blocking, 310, ts.N_JOINT) == 83_633_634 <= 83_886_080
    assert vq_size_bits(blocking, 311, ts.N_JOINT) > 83_886_080
    rows = {r["n_codewords"]: r for r in sv.size_table(THESIS)}
    assert rows[310]["largest_fitting"] and not rows[311]["fits_10mb"]
    assert rows[256]["size_bits"] == rows[256]["thesis_size_bits"]
    assert rows[256]["ratio"] == pytest.approx(0.016, abs=5e-4)          # "1 : 0.016"


def test_the_packed_map_is_eq_6_22_rounded_up_to_whole_bytes():
    blocking = sv.blocking8(THESIS)
    rng = np.random.default_rng(0)
    vq = VQMap(rng.integers(0, 256, blocking.n_vectors),
               rng.integers(0, ts.N_JOINT, (256, blocking.n_elements)), blocking, ts.N_JOINT)
    data = vq.tobytes()
    assert len(data) == -(-69_074_208 // 8) == 8_634_276
    back = VQMap.frombytes(data, blocking, 256, ts.N_JOINT)
    assert_array_equal(back.omega, vq.omega)
    assert_array_equal(back.codebook, vq.codebook)


def test_the_blocking_is_eq_6_21():
    blocking = sv.blocking8(THESIS)
    assert blocking.contiguous
    i = np.random.default_rng(1).integers(0, THESIS.n_states, 1000)
    x1, x2, y1, y2, t1, t2, r, phi = ts.unravel(THESIS, i).T
    assert_array_equal(blocking.nu(i), 1134 * x1 + 81 * x2 + 9 * y1 + y2)
    assert_array_equal(blocking.epsilon(i), 2565 * t1 + 171 * t2 + 19 * r + phi)
    # the reshape of a contiguous blocking is the general gather of Eq. 3.15
    small = sv.blocking8(ts.GRIDS["coarse"])
    per_state = np.arange(small.n_states)
    assert_array_equal(small.vectors(per_state), per_state[small.state_table()])
    assert_array_equal(small.unblock(small.vectors(per_state)), per_state)


def test_difference_count_is_eq_7_5_of_the_map(coarse):
    _, tables, vi8 = coarse
    _, _, table = materialised(vi8, tables, "difference_count")
    codes = es.read_map(vi8)
    ordinary = codes < ts.N_JOINT
    want = vqd.difference_count_distortion(np.where(ordinary, codes, 0), ts.N_JOINT, ~ordinary)
    assert_array_equal(table.reshape(want.shape), want)


def test_state_value_distortions_vanish_at_the_maps_actions_and_at_virtual_states(coarse):
    _, tables, vi8 = coarse
    grid, source, table = materialised(vi8, tables, "state_value")
    codes = es.read_map(vi8)
    flat = table.reshape(grid.n_states, ts.N_JOINT)
    ordinary = np.flatnonzero(codes < ts.N_JOINT)
    assert not flat[ordinary, codes[ordinary]].any()
    assert not flat[codes >= ts.N_JOINT].any()
    assert source.bound == 65_535 and np.abs(flat).max() <= 65_535
    # one vector on its own is its group's row
    assert_array_equal(source.vector(17), table[17])


def test_split_equals_the_in_memory_doubling_bitwise(coarse, split_run):
    tmp, tables, vi8 = coarse
    _, _, table = materialised(vi8, tables, "state_value")
    sizes = [1, 2, 4, 8, 16]
    want = doubling_codebooks(table.astype(np.float64), sizes, 40)
    assert [s["n_codewords"] for s in split_run["stages"]] == sizes
    folder = Path(split_run["store"])
    for size in sizes:
        arrays, _ = store.read_store(folder / f"stage-{size:04d}.zarr")
        res = want[size][0]
        assert_array_equal(arrays["codebook"], res.clustering.codebook)
        assert_array_equal(arrays["assignment"], res.clustering.assignment)
        assert_array_equal(arrays["history"], res.history)


def test_half_step_maps_carry_their_total_distortion(coarse, split_run):
    tmp, tables, vi8 = coarse
    grid, _, table = materialised(vi8, tables, "state_value")
    maps = split_run["maps"]
    last = split_run["stages"][-1]
    assert len(maps) == 2 * last["iterations"]
    assert [m["kind"] for m in maps[:2]] == ["composition", "computation"]
    for m in maps:
        vq = sv.read_vqmap(m["path"], grid)
        cost = table[np.arange(table.shape[0])[:, None], np.arange(table.shape[1])[None, :],
                     vq.codebook[vq.omega]].sum()
        assert cost == store.read_attrs(m["path"])["total_distortion"]
    assert np.all(np.diff([store.read_attrs(m["path"])["total_distortion"]
                           for m in maps]) <= 0)   # Lloyd never raises the total


@pytest.mark.parametrize("start", ["sample", "partition"])
def test_other_starts_equal_in_memory_lloyd(coarse, start):
    tmp, tables, vi8 = coarse
    grid, source, table = materialised(vi8, tables, "state_value")
    man = sv.compress8(vi8, tables, tmp / "vq", tmp / f"{start}.json", n_codewords=N_C,
                       start=start, max_iterations=40, checkpoint_seconds=1e9)
    arrays, _ = store.read_store(Path(man["store"]) / f"stage-{N_C:04d}.zarr")
    nv = table.shape[0]
    if start == "sample":
        init = table[np.arange(N_C) * nv // N_C].argmin(axis=2)
        want = lloyd(table.astype(np.float64), init)
        assert_array_equal(arrays["history"], want.history)
    else:
        labels = np.arange(nv) * N_C // nv
        T = np.stack([table[labels == c].sum(axis=0) for c in range(N_C)])
        want = lloyd(table.astype(np.float64), T.argmin(axis=2))
        assert arrays["history"][0, 1] == T.min(axis=2).sum()
        assert_array_equal(arrays["history"][1:], want.history)
    assert_array_equal(arrays["codebook"], want.clustering.codebook)
    assert_array_equal(arrays["assignment"], want.clustering.assignment)


RUN = """
import sys
from vqmdp.experiments import scoring_vq as sv
sv.compress8(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], n_codewords=16,
             start="split", max_iterations=40, checkpoint_seconds=0.3)
"""


def test_killed_by_sigkill_anywhere_it_resumes_bitwise(coarse, split_run, tmp_path):
    """The job in a process of its own, killed (SIGKILL) at random moments inside the passes
    of three stages (it saves a checkpoint every 0.3 s), then run again to the end: every
    stage and every half-step map equals the uninterrupted run's."""
    _, tables, vi8 = coarse
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "2"}
    args = [sys.executable, "-c", RUN, str(vi8), str(tables), str(tmp_path / "vq"),
            str(tmp_path / "split.json")]
    work = tmp_path / "vq" / "vq8-state_value-split-16.work"
    rng = np.random.default_rng(3)
    kills = 0
    for stage in (2, 8, 16):   # once the stage's first checkpoint is written, a random moment
        proc = subprocess.Popen(args, env=env, start_new_session=True)
        deadline = time.monotonic() + 300
        while proc.poll() is None and time.monotonic() < deadline \
                and not (work / f".lloyd-{stage:04d}.checkpoint" / "latest").exists():
            time.sleep(0.05)
        time.sleep(rng.uniform(0.0, 0.6))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
    assert kills >= 2
    subprocess.run(args, env=env, check=True, timeout=600)
    got = json.loads((tmp_path / "split.json").read_text())
    assert [s["total"] for s in got["stages"]] == [s["total"] for s in split_run["stages"]]
    want_folder, got_folder = Path(split_run["store"]), Path(got["store"])
    for s in split_run["stages"]:
        name = f"stage-{s['n_codewords']:04d}.zarr"
        a, b = store.read_store(want_folder / name)[0], store.read_store(got_folder / name)[0]
        for key in a:
            assert_array_equal(a[key], b[key])
    assert len(got["maps"]) == len(split_run["maps"])
    for m, n in zip(split_run["maps"], got["maps"]):
        assert_array_equal(store.read_array(m["path"], "packed"),
                           store.read_array(n["path"], "packed"))


def test_inspect_shows_where_the_lloyd_run_stands(split_run, capsys):
    from vqmdp import cli

    assert cli.main(["inspect", split_run["store"]]) == 0
    out = capsys.readouterr().out
    assert "(finished)" in out and "start: split   N_c: 16" in out
    last = split_run["stages"][-1]
    assert f"N_c =    16: {last['iterations']:>3} iterations, total {last['total']:,}" in out
    assert f"half-step maps stored: {len(split_run['maps'])}" in out


def test_a_work_folder_of_other_settings_is_refused_naming_them(coarse, tmp_path):
    _, tables, vi8 = coarse
    work = tmp_path / "vq" / "vq8-state_value-sample-4.work"
    work.mkdir(parents=True)
    (work / "run.json").write_text(json.dumps({"fingerprint": {"code": "old"}, "stages": []}))
    with pytest.raises(sv.CheckpointMismatch, match="code, map, settings"):
        sv.compress8(vi8, tables, tmp_path / "vq", tmp_path / "m.json", n_codewords=4,
                     start="sample", max_iterations=2, parts={"code": "new"})
    man = sv.compress8(vi8, tables, tmp_path / "vq", tmp_path / "m.json", n_codewords=4,
                       start="sample", max_iterations=2, parts={"code": "new"}, restart=True)
    assert man["iterations"] <= 2 and Path(man["store"]).name == "vq8-state_value-sample-4"


def test_evaluation_chooses_and_exports_the_smallest_step_map(coarse, split_run, tmp_path):
    from vqmdp.experiments import scoring_vq_eval as ev

    tmp, tables, vi8 = coarse
    man = tmp / "split.json"
    csv = tmp_path / "half_steps.csv"
    df = ev.half_step_table(tables, vi8, man, csv, 200, 0, 60)
    assert list(df["half_step"]) == list(range(len(split_run["maps"]) + 1))
    assert df.loc[0, "kind"] == "8d map"
    # the 8-D map's row is a run of the 8-D map itself
    e = ev.Evaluation(tables, vi8, 200, 0, 60)
    assert df.loc[0, "success_rate"] == e.run8(e.map8).success_rate
    chosen = ev.chosen_maps(df)
    vq = df[df["half_step"] > 0]
    assert chosen["convergent_vq"]["half_step"] == vq["half_step"].max()
    steps = vq["mean_steps_common_8d"].fillna(np.inf)
    assert chosen["smallest_step_vq"]["half_step"] == vq.loc[steps.idxmin(), "half_step"]
    assert steps[vq["half_step"] == chosen["smallest_step_vq"]["half_step"]].iloc[0] == steps.min()
    info = ev.export_chosen(man, csv, tmp_path / "map.bin", tmp_path / "map.json")
    data = (tmp_path / "map.bin").read_bytes()
    assert len(data) == info["size_bytes"] == -(-info["size_bits"] // 8)
    grid = ts.GRIDS["coarse"]
    stored = sv.read_vqmap(next(m["path"] for m in split_run["maps"]
                                if m["half_step"] == info["half_step"]), grid)
    back = VQMap.frombytes(data, sv.blocking8(grid), info["n_codewords"], ts.N_JOINT)
    i = np.arange(grid.n_states)
    assert_array_equal(back.lookup(i), stored.to_policy())
    assert json.loads((tmp_path / "map.json").read_text())["sha256"] == info["sha256"]


def test_inspect_shows_the_pass_of_an_interrupted_run(coarse, tmp_path, monkeypatch, capsys):
    from vqmdp import cli

    _, tables, vi8 = coarse
    real, calls = sv.ScoringDistortions.distortions, {"n": 0}

    def dying(self, group):
        calls["n"] += 1
        if calls["n"] > 150:          # the second pass of the single stage, 42 groups in
            raise KeyboardInterrupt
        return real(self, group)

    monkeypatch.setattr(sv.ScoringDistortions, "distortions", dying)
    with pytest.raises(KeyboardInterrupt):
        sv.compress8(vi8, tables, tmp_path, tmp_path / "m.json", n_codewords=8,
                     start="partition", max_iterations=5, checkpoint_seconds=0.0)
    work = tmp_path / "vq8-state_value-partition-8.work"
    assert cli.main(["inspect", str(work)]) == 0
    out = capsys.readouterr().out
    assert "(in progress)" in out and "half-step maps stored: 1" in out
    assert "N_c = 8 in progress: iteration 2, 42 of 108 groups of its pass done" in out


def test_consistency_table_on_the_coarse_grid(coarse, split_run, tmp_path):
    """consistency.csv: every map's predictions are the DP's values at the starts' states,
    its realised steps and events those of the simulator's trials from the same starts."""
    from vqmdp.experiments import scoring_consistency as sc
    from vqmdp.experiments import scoring_vq_eval as ev
    from vqmdp.sim import scoring as sim
    from vqmdp.tasks.robocup import relative_ball

    tmp, tables, vi8 = coarse
    vi5 = tmp_path / "vi5.zarr"
    es.value_iterate5(tables, vi5, "zero", 5000)
    half_steps = tmp_path / "half_steps.csv"
    ev.half_step_table(tables, vi8, tmp / "split.json", half_steps, 300, 0, 60)
    csv = tmp_path / "consistency.csv"
    df = sc.consistency(tables, vi5, csv, 300, 0, 60, vi8=vi8, vq_manifest=tmp / "split.json",
                        half_steps_csv=half_steps)
    assert set(df["map"]) == {"8d", "5d_two", "5d_one", "smallest_step_vq", "convergent_vq"}
    grid, arrays, _ = es.load_tables(tables)
    starts = sim.random_starts(300, 0)
    # the start states by hand: Robot2 the seeing robot with the smaller r
    V8 = es.read_values(vi8)
    predicted = []
    for row in starts:
        views = [relative_ball(*row[3 * q:3 * q + 3], *row[6:]) for q in range(2)]
        seen = [ts.sees(*v) for v in views]
        r2 = 0 if seen[0] and (not seen[1] or views[0][0] <= views[1][0]) else 1
        robot1, robot2 = row[3 * (1 - r2):3 * (1 - r2) + 3], row[3 * r2:3 * r2 + 3]
        s = ts.continuous_index8(*grid.edges5(), *robot1, *robot2, *views[r2])
        predicted.append(np.inf if V8[s] == 65535 else V8[s] / 100.0)
    predicted = np.array(predicted)
    trials = sim.run("8d", grid, starts, actions8=es.read_map(vi8),
                     teleport5=arrays["teleport"].reshape(grid.shape5),
                     goal_counts=arrays["goal_counts"], max_decisions=60)
    row = df[(df["map"] == "8d") & (df["item"] == "all")].iloc[0]
    assert row["n"] == 300 and row["success_rate"] == trials.success_rate
    ok = trials.success & np.isfinite(predicted)
    assert row["predicted_steps"] == pytest.approx(predicted[ok].mean())
    assert row["realised_steps"] == pytest.approx(trials.steps[ok].mean())
    assert row["gap_mean"] == pytest.approx((trials.steps[ok] - predicted[ok]).mean())
    assert row["fallback_share"] == pytest.approx(trials.fallbacks().sum() / trials.steps.sum())
    inside = np.isfinite(predicted) & (predicted <= 30)      # half the 60-decision cap
    assert row["n_inside"] == inside.sum()
    if (inside & trials.success).any():
        ok = inside & trials.success
        assert row["gap_mean_inside"] == pytest.approx((trials.steps[ok] - predicted[ok]).mean())
    # the kinds partition the starts
    kinds = df[(df["map"] == "8d") & (df["section"] == "start") & (df["item"] != "all")]
    assert kinds["n"].sum() == 300
    s8, _ = sim.start_states(grid, starts)
    assert (kinds.set_index("item").loc["final", "n"]
            == int(arrays["final5"][np.ravel_multi_index(tuple(ts.unravel(grid, s8)[:, [1, 3, 5, 6, 7]].T),
                                                          grid.shape5)].sum()))
    events = df[(df["map"] == "8d") & (df["section"] == "event")].set_index("item")
    assert events.loc["map_swaps", "n"] == trials.event("map_swaps").sum()
    assert events.loc["map_walks", "as_modelled_share"] == pytest.approx(
        1 - trials.event("map_walks_lost_ball").sum() / trials.event("map_walks").sum())
    # paired rows: the 8-D trials grouped by what they met at reverse codes, beside two robots
    # with the 5-D map from the same starts
    paired = df[(df["map"] == "8d") & (df["section"] == "paired")].set_index("item")
    assert list(paired.index) == list(sc.PAIRED_GROUPS) and paired["n"].sum() == 300
    five = sim.run("5d_two", grid, starts, policy5=store.read_array(vi5, "map"),
                   teleport5=arrays["teleport"].reshape(grid.shape5),
                   goal_counts=arrays["goal_counts"], max_decisions=60)
    codes = trials.event("map_swaps") + trials.event("fallback_blind")
    none = codes == 0
    assert paired.loc["no_reverse_code", "n"] == none.sum()
    if none.any():
        assert paired.loc["no_reverse_code", "success_rate"] == trials.success[none].mean()
        assert paired.loc["no_reverse_code", "success_rate_5d_two"] == five.success[none].mean()
    many = trials.fallbacks() >= 5
    assert paired.loc["fallbacks_5_plus", "n"] == many.sum()
    two = df[(df["map"] == "5d_two") & (df["item"] == "all")].iloc[0]
    assert two["success_rate"] == five.success_rate
    assert set(df.loc[df["section"] == "paired", "map"]) == {"8d", "smallest_step_vq",
                                                             "convergent_vq"}
    assert pd.read_csv(csv).shape == df.shape
