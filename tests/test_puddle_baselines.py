"""The baseline and peer jobs (vqmdp.experiments.puddle_baselines) on small stores."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp import store
from vqmdp.baselines import peers, tilecoding, tree, valuefn
from vqmdp.plots.baselines import pareto
from vqmdp.experiments import puddle_baselines as pb
from vqmdp.sim import puddle as sim

EVAL = {"starts_per_axis": 30, "seed": 3, "max_steps": 400}


@pytest.fixture(scope="module")
def stores(stores20):
    return {**stores20, "d": stores20["table"].reshape(400, -1)}


# ----------------------------------------------------------------------------- resumption
def test_tile_store_holds_the_five_tilings(tmp_path, stores):
    vi = {"theta": 1e-6, "max_sweeps": 10_000, "order": "ascending"}
    tr = {"eta": 1e-7, "renormalise": True, "reward_points_per_axis": 10}
    tc = pb.tile_values(20, tmp_path / "tile.zarr", vi, tr, plain_vi=stores["vi"])
    assert tc.n_layers == 5 and tc.size_bits(8) == tilecoding.tile_size_bits(20, 8) == (400 + 4 * 21**2) * 8
    assert_allclose(tc.values[0], stores["V"])          # S_0 is the plain 20^2 function
    direct = tilecoding.tile_coding(20, shifts=tilecoding.THESIS_SHIFTS[1:2], **vi, **tr)
    assert_allclose(tc.values[1], direct.values[0])
    again = pb.load_tile_coding(tmp_path / "tile.zarr")
    pts = np.random.default_rng(0).random((50, 2))
    assert_allclose(again.value_function(16)(pts), tc.value_function(16)(pts))


def test_value_function_agents_table(tmp_path, stores):
    df = pb.evaluate_value_functions("interpolation", stores["vi"], tmp_path / "vf.csv", [2, 5],
                                     [8], **EVAL)
    assert list(df["samples"]) == [2, 5] and set(df["bits"]) == {8}
    assert (df["size_bits"] == 400 * 8).all() and (df["n_runs"] == 900).all()
    # the same agent run directly
    policy = valuefn.ValueFunctionPolicy(pb.value_function("interpolation", stores["vi"], 8), 5)
    ev = valuefn.evaluate_value_policy(policy, sim.start_points(30), 3, 400).summary()
    assert_allclose(df["minus_J_steps"].iloc[1], ev["minus_J_steps"])
    assert pd.read_csv(tmp_path / "vf.csv").shape == df.shape


# ----------------------------------------------------------------------------- trees
def test_tree_job_rows_and_store(tmp_path, stores):
    df = pb.trees(stores["dist"], tmp_path / "trees.zarr", tmp_path / "trees.csv", 60, **EVAL)
    assert list(df["n_nodes_requested"]) == tree.thesis_node_counts(60)
    for _, row in df.iterrows():
        t = pb.load_tree(tmp_path / "trees.zarr", row["n_nodes_requested"])
        assert t.n_nodes == row["n_nodes"] and t.size_bits == row["size_bits"]
        assert t.memory().action_bits == row["action_bits"] == 2 * t.n_leaves
        k = t.exact_resolution
        ev = sim.evaluate(t.to_policy(k), k, sim.start_points(30), seed=3, max_steps=400).summary()
        assert_allclose(row["minus_J_steps"], ev["minus_J_steps"])
    direct = tree.build_tree(stores["d"], 40)
    assert_array_equal(pb.load_tree(tmp_path / "trees.zarr", 40).fields, direct.tree.fields)
    with pytest.raises(KeyError, match="grown to 41"):
        pb.load_tree(tmp_path / "trees.zarr", 41)


def test_table3_2_breakdown(tmp_path, stores):
    pb.trees(stores["dist"], tmp_path / "trees.zarr", tmp_path / "trees.csv", 30, **EVAL)
    df = pb.table3_2(tmp_path / "trees.zarr", [30], {}, [10, 20], tmp_path / "t.csv")
    t = pb.load_tree(tmp_path / "trees.zarr", 30)
    w = int(np.ceil(np.log2(t.n_nodes + 4)))
    first = df.iloc[0]
    assert first["size_bits"] == 2 * t.n_nodes * w and first["action_bits"] == 2 * t.n_leaves
    maps = df[df["structure"] == "state-action map"]
    assert list(maps["size_bits"]) == [200, 800] and (maps["action_percent"] == 100).all()


# ----------------------------------------------------------------------------- peers
def test_peer_job_rows(tmp_path, stores):
    df = pb.peer_policies(stores["vi"], stores["dist"], tmp_path / "p.zarr", tmp_path / "p.csv",
                          [2, 10, 1000], [1, 4, 30], ["zlib", "zstd"], **EVAL)
    assert list(df["kind"]) == ["decision_tree"] * 3 + ["kmeans_vq"] * 2 + ["zlib", "zstd"]
    plain = sim.evaluate(stores["policy"], 20, sim.start_points(30), seed=3, max_steps=400)
    zl = df[df["kind"] == "zlib"].iloc[0]
    assert not zl["random_access"]
    assert zl["minus_J_steps"] == pytest.approx(plain.summary()["minus_J_steps"])
    assert zl["size_bits"] == peers.compressed_sizes(stores["policy"], 4, ("zlib",))["zlib"]
    km = df[(df["kind"] == "kmeans_vq") & (df["parameter"] == 4)].iloc[0]
    assert km["size_bits"] == 20 * 2 + 4 * 20 * 2
    dt = df[df["kind"] == "decision_tree"]
    assert dt["n_leaves"].iloc[0] <= 2 and dt["size_bits"].is_monotonic_increasing
    arrays, attrs = store.read_store(tmp_path / "p.zarr")
    assert "tree_10" in arrays and "omega_4" in arrays and len(attrs["summary"]) == len(df)


# ----------------------------------------------------------------------------- the comparison
def test_smallest_per_target_by_hand():
    pts = pd.DataFrame({"kind": ["a", "a", "a", "b"], "N": [1, 2, 3, 4],
                        "parameter": ["x", "y", "z", "w"], "size_bits": [10, 20, 5, 7],
                        "minus_J_steps": [21.0, 20.5, 30.0, 20.0], "minus_J_stderr": 0.0,
                        "n_runs": 1, "random_access": True})
    out = pb.smallest_per_target(pts, [20.6, 25.0, 19.0])
    got = {(r.target_minus_J_steps, r.kind): r.size_bits for r in out.itertuples()}
    assert got[(20.6, "a")] == 20 and got[(25.0, "a")] == 10 and got[(20.6, "b")] == 7
    assert np.isnan(got[(19.0, "a")]) and np.isnan(got[(19.0, "b")])


def test_pareto_front_by_hand():
    pts = pd.DataFrame({"size_bits": [1, 2, 3, 4, 5], "minus_J_steps": [30, 25, 26, 21, 21]})
    assert list(pareto(pts)["size_bits"]) == [1, 2, 4]
