"""vqmdp.experiments.puddle_vq and the whole chain of ch. 3 on the puddle world:
state-value distortion, horizontal blocking, PNN, Lloyd, evaluation in the continuous world."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from vq_reference import map_distortion

from vqmdp import dp, store
from vqmdp.experiments import puddle_vq
from vqmdp.mdp.stored import save_mdp
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap

VQ_COLUMNS = ["distortion", "w_x", "w_y", "N", "n_codewords", "size_bits", "minus_J_steps",
              "capped_runs"]


# ----------------------------------------------------------------------------- Table 3.1
def hand_tables():
    plain = pd.DataFrame({"N": [1600, 100, 6400, 400], "size_bits": [3200, 200, 12_800, 800],
                          "minus_J_steps": [20.5, 22.0, 20.3, 20.87]})
    vq = pd.DataFrame([
        ("state_value", 20, 1, 400, 2, 180, 21.5, 0),       # qualifies for N = 100 (0.9)
        ("state_value", 20, 1, 400, 1, 140, 23.0, 0),       # smaller, but worse than 22.0
        ("state_value", 40, 1, 1600, 1, 160, 21.9, 3),      # qualifies for 100: 160 bit ...
        ("state_value", 20, 1, 400, 3, 160, 21.0, 1),       # ... tied on size, better -J: chosen
        ("state_value", 10, 1, 100, 2, 50, 20.0, 0),        # not from a finer map for anyone
        ("state_value", 20, 1, 400, 6, 300, 20.5, 0),       # same N as 400: not finer
        ("difference_count", 40, 1, 1600, 2, 50, 20.0, 0),  # another measure
        ("state_value", 4, 10, 1600, 2, 60, 20.0, 0),       # not horizontal (w_y = 10)
        ("state_value", 20, 1, 1600, 2, 70, 20.0, 0),       # not horizontal (w_x^2 != N)
        ("state_value", 40, 1, 1600, 4, 480, 20.88, 0),     # worse than 20.87
        ("state_value", 40, 1, 1600, 5, 520, 20.79, 0),     # chosen for N = 400: 0.65
        ("state_value", 40, 1, 1600, 6, 600, 20.87, 0),     # equal -J qualifies, but larger
        ("state_value", 80, 1, 6400, 2, 400, 20.9, 0),      # finer than 1600 but worse
        ("state_value", 80, 1, 6400, 3, 1000, 20.5, 2),     # -J equal to 1600's: chosen
    ], columns=VQ_COLUMNS)
    return vq, plain


def test_effective_compression(tmp_path):
    vq, plain = hand_tables()
    out = puddle_vq.effective_compression(vq, plain, tmp_path / "t31.csv")
    assert_array_equal(out["N"], [100, 400, 1600, 6400])
    assert_array_equal(out["size_bits"], [200, 800, 3200, 12_800])
    r100, r400, r1600, r6400 = (out.iloc[k] for k in range(4))
    assert (r100["vq_N"], r100["vq_n_codewords"], r100["vq_size_bits"]) == (400, 3, 160)
    assert r100["vq_minus_J_steps"] == 21.0 and r100["vq_capped_runs"] == 1
    assert r100["effective_compression_ratio"] == pytest.approx(160 / 200)
    assert (r400["vq_N"], r400["vq_n_codewords"], r400["vq_size_bits"]) == (1600, 5, 520)
    assert r400["vq_minus_J_steps"] == 20.79
    assert r400["effective_compression_ratio"] == pytest.approx(520 / 800)
    assert (r1600["vq_N"], r1600["vq_n_codewords"], r1600["vq_size_bits"]) == (6400, 3, 1000)
    assert r1600["vq_capped_runs"] == 2
    assert r1600["effective_compression_ratio"] == pytest.approx(1000 / 3200)
    # nothing is finer than the N = 6400 map: its VQ columns stay empty
    for col in ("vq_N", "vq_n_codewords", "vq_size_bits", "vq_minus_J_steps",
                "effective_compression_ratio"):
        assert np.isnan(r6400[col])
    # the thesis's row for N = 20^2 rides along; N = 10^2 and 40^2 have none
    assert r400["thesis_vq_size_bits"] == 520
    assert r400["thesis_effective_compression_ratio"] == 0.65
    assert np.isnan(r100["thesis_vq_size_bits"]) and np.isnan(r1600["thesis_vq_size_bits"])
    back = pd.read_csv(tmp_path / "t31.csv")
    assert_array_equal(back["vq_size_bits"].fillna(-1), [160, 520, 1000, -1])


def test_effective_compression_other_measure_and_none(tmp_path):
    vq, plain = hand_tables()
    out = puddle_vq.effective_compression(vq, plain, tmp_path / "dc.csv", measure="difference_count")
    assert_array_equal(out["vq_size_bits"].fillna(-1), [50, 50, -1, -1])
    assert_allclose(out["effective_compression_ratio"].fillna(-1), [0.25, 50 / 800, -1, -1])
    out = puddle_vq.effective_compression(vq, plain, tmp_path / "cc.csv", measure="control_input")
    assert "effective_compression_ratio" not in out or out["effective_compression_ratio"].isna().all()
    assert_array_equal(out["N"], [100, 400, 1600, 6400])


def test_blocking_for_takes_w_x_then_w_y():
    b = puddle_vq.blocking_for(10, 5, 2)                 # Fig. 3.7
    assert b == Blocking((10, 10), (2, 5))
    assert int(b.nu(16)) == 1 and int(b.epsilon(16)) == 6
    assert puddle_vq.blocking_for(20, 20, 1) == Blocking.horizontal((20, 20))


# ----------------------------------------------------------------------------- store to store
def test_store_pipeline(tmp_path, model10, vi10):
    res = vi10[0]
    mdp_path, vi_path = tmp_path / "mdp.zarr", tmp_path / "vi.zarr"
    save_mdp(mdp_path, model10)
    store.write_store(vi_path, {"V": res.V, "policy": res.policy.astype(np.uint8),
                                "terminal": model10.terminal}, {"n": 10})
    table = puddle_vq.distortions(mdp_path, vi_path, tmp_path / "d.zarr", "state_value", 10, 1)
    d = vqd.state_value_distortion(model10, res.V, res.policy)
    b = Blocking.horizontal((10, 10))
    assert_array_equal(table, vqd.blocked(d, b))
    assert_array_equal(store.read_array(tmp_path / "d.zarr", "distortion"), table)
    attrs = store.read_attrs(tmp_path / "d.zarr")
    assert attrs["blocking"] == {"shape": [10, 10], "widths": [1, 10]}
    assert (attrs["measure"], attrs["n"], attrs["n_actions"]) == ("state_value", 10, 4)

    rows = puddle_vq.cluster(tmp_path / "d.zarr", tmp_path / "vq.zarr", [1, 2, 3, 10, 64], 100)
    assert [r["n_codewords"] for r in rows] == [1, 2, 3, 10]        # 64 > N_nu is dropped
    maps = puddle_vq.load_vqmaps(tmp_path / "vq.zarr")
    start = pnn(table, [1, 2, 3, 10])
    for r in rows:
        c = r["n_codewords"]
        ref = lloyd(table, start[c].codebook, max_iterations=100).clustering
        assert_array_equal(maps[c].omega, ref.assignment)
        assert_array_equal(maps[c].codebook, ref.codebook)
        assert maps[c].blocking == b
        assert r["size_bits"] == 10 * (c - 1).bit_length() + 10 * c * 2
        assert r["pnn_distortion"] == start[c].total
        assert r["lloyd_distortion"] == ref.total <= start[c].total
        assert map_distortion(d, maps[c].to_policy()) == pytest.approx(r["lloyd_distortion"], abs=1e-9)

    df = puddle_vq.evaluate(tmp_path / "vq.zarr", tmp_path / "ev.csv", starts_per_axis=20,
                            seed=3, max_steps=500)
    assert list(df["n_codewords"]) == [1, 2, 3, 10]
    assert (df["N"] == 100).all() and (df["w_x"] == 10).all() and (df["w_y"] == 1).all()
    assert (df["distortion"] == "state_value").all()
    for _, row in df.iterrows():
        ev = sim.evaluate(maps[int(row["n_codewords"])].to_policy(), 10, sim.start_points(20),
                          seed=3, max_steps=500).summary()
        assert row["minus_J_steps"] == pytest.approx(ev["minus_J_steps"], rel=1e-12)
        assert row["capped_runs"] == ev["capped_runs"]


# ----------------------------------------------------------------------------- end to end
def vq_chain(model, result, grid):
    n = model.shape[0]
    b = Blocking.horizontal((n, n))
    d = vqd.state_value_distortion(model, result.V, result.policy)
    table = vqd.blocked(d, b)
    start = pnn(table, grid)
    out = {}
    for c in grid:
        refined = lloyd(table, start[c].codebook)
        assert refined.clustering.total <= start[c].total + 1e-12
        vq = VQMap.from_clustering(refined.clustering, b, model.n_actions)
        assert map_distortion(d, vq.to_policy()) == pytest.approx(refined.clustering.total, abs=1e-8)
        out[c] = vq
    return out


def test_end_to_end_n20(model20, vi20):
    res = vi20[0]
    maps = vq_chain(model20, res, [4, 5, 6, 7, 8, 20])
    free = ~model20.terminal
    # N_c = N_nu: every row is its own codeword, the map comes back unchanged
    assert_array_equal(maps[20].to_policy()[free], res.policy[free])
    assert maps[20].size_bits == 20 * 5 + 20 * 20 * 2
    starts = sim.start_points(100)
    for c, bits in zip((4, 5, 6, 7, 8), (200, 260, 300, 340, 380)):
        assert maps[c].size_bits == bits                 # 20 ceil(log2 N_c) + 20 N_c 2
        assert maps[c].n_codewords == c
        ev = sim.evaluate(maps[c].to_policy(), 20, starts, seed=1).summary()
        assert np.isfinite(ev["minus_J_steps"]) and ev["minus_J_steps"] >= 1.0
        assert 0 <= ev["capped_runs"] <= ev["n_runs"] == 10_000
    # the uncompressed map, same starts and seed: the thesis's 20.87 within a few stderr
    ev = sim.evaluate(maps[20].to_policy(), 20, starts, seed=1).summary()
    assert ev["capped_runs"] == 0
    assert abs(ev["minus_J_steps"] - 20.87) < 0.4


def test_table_3_1_first_row():
    """Table 3.1 (a-2): the N = 40^2 map compressed to N_c = 5 takes 520 bit and gives
    -J = 20.79 (thesis, 10^6 starts); here 10^4 starts, stderr ~0.12."""
    model = puddle.build_model(40)
    res = dp.value_iteration(model, theta=1e-8)
    maps = vq_chain(model, res, [5])
    assert maps[5].size_bits == 520
    ev = sim.evaluate(maps[5].to_policy(), 40, sim.start_points(100), seed=0).summary()
    assert ev["capped_runs"] == 0
    assert abs(ev["minus_J_steps"] - 20.79) < 0.4
