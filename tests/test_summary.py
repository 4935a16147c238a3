"""vqmdp.experiments.summary: the ch. 7 tables from the tasks' results, missing rows marked.

P_same is checked against a brute-force count over every pair of cells on small hand-made
maps; benchmark files are Snakemake's own TSV format; Table 7.7's rule on hand-made scores.
"""
from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd
import pytest

from vqmdp import store
from vqmdp.experiments import summary as sm
from vqmdp.tasks import acrobot_grid as ag

BENCH_TSV = ("s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
             "{s}\t0:00:{s:02.0f}\t{rss}\t900.1\t200.0\t210.0\t0.1\t2.0\t95.0\t{s}\n")


def brute_p_same(a, periodic, moore=False):
    """Every unordered pair of cells that differ by one step along one axis (wrapping where
    periodic), counted once; with ``moore`` every pair whose indices differ by at most one on
    each axis (diagonals too)."""
    shape = a.shape
    pairs = set()
    steps = ([o for o in itertools.product((-1, 0, 1), repeat=len(shape)) if any(o)] if moore
             else [tuple(int(k == m) for m in range(len(shape))) for k in range(len(shape))])
    for idx in itertools.product(*map(range, shape)):
        for o in steps:
            j = [i + d for i, d in zip(idx, o)]
            ok = True
            for k, wrap in enumerate(periodic):
                if not 0 <= j[k] < shape[k]:
                    if not wrap or shape[k] < 3:
                        ok = False
                    j[k] %= shape[k]
            if ok:
                pairs.add(frozenset((idx, tuple(j))))
    same = sum(a[tuple(sorted(p)[0])] == a[tuple(sorted(p)[-1])] for p in pairs)
    return same / len(pairs)


def test_p_same_of_a_hand_made_map():
    # 2 x 3, axes (y, x): rows 0 0 1 / 0 1 1 -> x pairs: (0,0) (0,1) (0,1) (1,1): 2 of 4 same;
    # y pairs: (0,0) (0,1) (1,1): 2 of 3 same -> pooled 4 / 7
    a = np.array([[0, 0, 1], [0, 1, 1]])
    r = sm.p_same(a.ravel(), a.shape, (False, False))
    assert r["p_same"] == pytest.approx(4 / 7) == r["p_same_unwrapped"]
    assert r["p_same_per_axis"] == pytest.approx([2 / 3, 2 / 4])
    # x wrapped: pairs (1, 0) in row 0 and (1, 0) in row 1 add 0 of 2 -> 4 / 9
    r = sm.p_same(a.ravel(), a.shape, (False, True))
    assert r["p_same"] == pytest.approx(4 / 9) == pytest.approx(brute_p_same(a, (False, True)))
    assert r["p_same_unwrapped"] == pytest.approx(4 / 7)


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True),
                                      (False, True, False)])
def test_p_same_equals_brute_force(periodic):
    rng = np.random.default_rng(3)
    a = rng.integers(0, 3, (4, 2, 5))
    r = sm.p_same(a.ravel(), a.shape, periodic)
    assert r["p_same"] == pytest.approx(brute_p_same(a, periodic))
    assert r["p_same_moore"] == pytest.approx(brute_p_same(a, periodic, moore=True))


def test_p_same_moore_of_a_hand_made_map():
    # 2 x 2: 0 0 / 0 1 -- faces (0,0) (0,1) (0,0) (0,1): 2 of 4; diagonals (0,1) (0,0): 1 of 2
    a = np.array([[0, 0], [0, 1]])
    assert sm.p_same_moore(a.ravel(), a.shape, (False, False)) == pytest.approx(3 / 6)
    assert sm.p_same(a.ravel(), a.shape, (False, False))["p_same"] == pytest.approx(2 / 4)


def test_acrobot_full_map_reads_the_mirror_cells():
    g = ag.AcrobotGrid(4, 4, 2, 4)
    policy = np.random.default_rng(0).integers(0, 3, g.n_states)
    full = sm.acrobot_full_policy(g, policy)
    assert full.shape == (4, 4, 2, 4)
    for cell in itertools.product(range(2, 4), range(4), range(2), range(4)):
        stored = ag.mirror_cell(g, *cell)
        s = ((stored[0] * 4 + stored[1]) * 2 + stored[2]) * 4 + stored[3]
        assert full[cell] == 2 - policy[s]            # torque negated (torque_index)


def test_benchmark_tsv_is_parsed_and_summed(tmp_path):
    a, b = tmp_path / "a.tsv", tmp_path / "b.tsv"
    a.write_text(BENCH_TSV.format(s=12.5, rss=300.0))
    b.write_text(BENCH_TSV.format(s=30.0, rss=512.0))
    assert sm.read_benchmark(a) == {"seconds": 12.5, "max_rss_mib": 300.0}
    r = sm.benchmarks([a, b, tmp_path / "absent.tsv"])
    assert r["status"] == "partial" and r["seconds"] == 42.5 and r["n_jobs"] == 2
    assert r["max_rss_mib"] == 512.0 and r["memory_bits"] == 512 * 2 ** 20 * 8
    assert r["missing"].endswith("absent.tsv")
    assert sm.benchmarks([tmp_path / "absent.tsv"])["status"] == sm.MISSING


def test_verdicts_follow_the_caption_rule():
    assert sm.verdicts({"state_value": 20.0, "difference_count": 21.0, "control_input": 25.0}) \
        == {"state_value": "better", "difference_count": "worse", "control_input": "worse"}
    assert sm.verdicts({"state_value": 20.0, "difference_count": 20.3, "control_input": 25.0}) \
        == {"state_value": "even", "difference_count": "even", "control_input": "worse"}
    assert sm.verdicts({"state_value": np.nan, "difference_count": 3.0}) == {
        "difference_count": "better"}


def test_tables_from_hand_made_results_mark_the_absent_tasks(tmp_path):
    """Puddle results present (a 10^2 and a 20^2 map, Table 3.1, Fig. 7.1, benchmarks); the
    other tasks absent: their rows say missing and name the files, with the thesis beside."""
    rng = np.random.default_rng(1)
    vi = {}
    for n in (10, 20):
        vi[str(n)] = tmp_path / f"vi{n}.zarr"
        store.write_store(vi[str(n)], {"policy": rng.integers(0, 4, n * n).astype(np.uint8)},
                          {"n": n})
    t31 = tmp_path / "table3_1.csv"
    pd.DataFrame({"N": [100, 400], "size_bits": [200, 800], "minus_J_steps": [21.3, 20.9],
                  "vq_N": [400, np.nan], "vq_n_codewords": [3, np.nan],
                  "vq_size_bits": [140, np.nan], "vq_minus_J_steps": [21.0, np.nan],
                  "vq_capped_runs": [0, np.nan],
                  "effective_compression_ratio": [0.7, np.nan]}).to_csv(t31, index=False)
    fig7_1 = tmp_path / "fig7_1.csv"
    pd.DataFrame({"distortion": ["uncompressed", "state_value", "state_value",
                                 "difference_count", "difference_count", "control_input"],
                  "N": [400, 400, 400, 400, 400, 400], "n_codewords": [np.nan, 2, 3, 2, 3, 2],
                  "minus_J_steps": [20.9, 21.0, 20.9, 22.0, 21.9, 30.0]}).to_csv(fig7_1,
                                                                                 index=False)
    dp_bench = tmp_path / "vi.tsv"
    dp_bench.write_text(BENCH_TSV.format(s=5.0, rss=100.0))
    sources = {"rows": {"puddle": {"vi": {k: str(v) for k, v in vi.items()},
                                   "table3_1": str(t31)},
                        "acrobot": {"vi": str(tmp_path / "no_vi.zarr"),
                                    "table5_6": str(tmp_path / "no_table5_6.csv")}},
               "benchmarks": {"puddle": {"files": [str(dp_bench)], "what": "n 20"}},
               "comparisons": {"puddle": str(fig7_1)}}
    out = {t: tmp_path / f"{t}.csv" for t in sm.SUMMARY_TABLES}
    sm.write_tables(sources, out)
    t1 = pd.read_csv(out["table7_1"]).set_index("task")
    coarse = t1.loc["puddle_coarse"]
    assert coarse["status"] == "ok" and coarse["N"] == 100 and coarse["vq_size_bits"] == 140
    policy = store.read_array(vi["10"], "policy").reshape(10, 10)
    assert coarse["p_same"] == pytest.approx(brute_p_same(policy, (False, False)), abs=1e-6)
    assert coarse["thesis_size_bits"] == 200 and coarse["thesis_p_same"] == 0.69
    # no 20^2 map has a VQ choice: the fine row would be the coarse one again, so it is missing
    assert t1.loc["puddle_fine", "status"] == sm.MISSING
    assert "only one map" in t1.loc["puddle_fine", "missing"]
    assert t1.loc["puddle_coarse", "note"].startswith("Table 3.1")      # no Table 4.3 given
    assert t1.loc["puddle_fine", "thesis_size_bits_corrected"] == 8.0e4
    assert t1.loc["acrobot", "thesis_vq_size_bits_corrected"] == 9.3e4
    for task in ("acrobot", "ball", "scoring"):
        assert t1.loc[task, "status"] == sm.MISSING and np.isnan(t1.loc[task, "p_same"])
    assert "no_vi.zarr" in t1.loc["acrobot", "missing"]
    t2 = pd.read_csv(out["table7_2"]).set_index("task")
    assert tuple(t2.loc["puddle_coarse", ["N", "N_nu", "N_eps", "N_c"]]) == (400, 20, 20, 3)
    assert t2.loc["ball", "thesis_N_eps"] == 405 and t2.loc["ball", "status"] == sm.MISSING
    t3 = pd.read_csv(out["table7_3"]).set_index("task")
    assert t3.loc["puddle", "seconds"] == 5.0 and t3.loc["puddle", "max_rss_mib"] == 100.0
    assert t3.loc["puddle", "thesis_time"].startswith("21 min")
    assert t3.loc["acrobot", "status"] == sm.MISSING
    t4 = pd.read_csv(out["table7_4"]).set_index("task")
    assert (t4["status"] == sm.MISSING).all() and t4.loc["acrobot", "thesis_seconds_high"] == 38 * 60
    t7 = pd.read_csv(out["table7_7"]).set_index("task")
    # common (N, N_c) = (400, 2) for all three: 21.0, 22.0, 30.0 -> better, worse, worse
    assert tuple(t7.loc["puddle", list(sm.MEASURES)]) == ("better", "worse", "worse")
    assert t7.loc["puddle", "state_value_score"] == 21.0
    assert t7.loc["acrobot", "status"] == sm.MISSING
    assert t7.loc["acrobot", "thesis_difference_count"] == "even"


def test_ball_row_reads_the_chosen_map(tmp_path):
    from vqmdp.tasks import ball as tb
    from vqmdp.tasks.ball_blockings import grid_from

    grid = grid_from("coarse")
    policy = np.random.default_rng(2).integers(0, len(tb.ACTIONS), grid.n_states)
    store.write_store(tmp_path / "vi.zarr", {"policy": policy.astype(np.int8)},
                      {"grid": grid.to_dict()})
    (tmp_path / "chosen.json").write_text(json.dumps(
        {"rule": "success above min_success", "blocking": "w1-1-4-3-5", "n_codewords": 4,
         "size_bits": 999}))
    r = sm.ball_row({"vi": tmp_path / "vi.zarr", "chosen": tmp_path / "chosen.json",
                     "n_parts": 3})
    assert r["N"] == grid.n_states == 7 * 5 * 12 * 3 * 5 and r["size_bits"] == grid.n_states * 6
    assert r["t2"] == (grid.n_states, 7 * 5, 4 * 3 * 5, 3, 4)
    assert r["ratio"] == pytest.approx(999 / (grid.n_states * 6))
    periodic = (False, False, True, False, False)                  # theta wraps
    assert r["p_same"] == pytest.approx(brute_p_same(policy.reshape(grid.shape), periodic))


def test_fine_puddle_row_is_the_200_map_when_there_is_one(tmp_path):
    t31 = tmp_path / "table3_1.csv"
    pd.DataFrame({"N": [100, 1600, 40000], "size_bits": [200, 3200, 80000],
                  "vq_N": [400, 6400, 160000], "vq_n_codewords": [3, 5, 36],
                  "vq_size_bits": [142, 900, 13000],
                  "effective_compression_ratio": [0.71, 0.28, 0.1625]}).to_csv(t31, index=False)
    vi = {}
    for n in (10, 200):
        vi[str(n)] = str(tmp_path / f"vi{n}.zarr")
        store.write_store(vi[str(n)], {"policy": np.zeros(n * n, dtype=np.uint8)}, {"n": n})
    rows = sm.puddle_rows({"table3_1": str(t31), "vi": vi})
    fine = rows["puddle_fine"]
    assert (fine["N"], fine["size_bits"], fine["vq_size_bits"]) == (40000, 80000, 13000)
    assert fine["p_same"] == 1.0 and fine["note"].startswith("Table 3.1 (VQ map; no Table 4.3")
    assert "N = 200^2 as the thesis" in fine["note"]
    assert fine["t2"] == (160000, 400, 400, None, 36)            # Table 7.2's fine row


def test_puddle_rows_take_table_4_3_when_it_exists(tmp_path):
    """Table 7.1's 142 bit and 0.71 are Table 4.3's tuned DLVQ map of the 20^2 map (N_c = 3)."""
    t43 = tmp_path / "table4_3.csv"
    pd.DataFrame({"N": [100, 400], "size_bits": [200, 800], "minus_J_steps": [21.29, 20.87],
                  "vq_N": [400, 1600], "vq_n_codewords": [3, 4], "vq_size_bits": [160, 400],
                  "dlvq_size_bits": [142, 326],
                  "compression_ratio": [0.71, 0.4075]}).to_csv(t43, index=False)
    t31 = tmp_path / "table3_1.csv"
    pd.DataFrame({"N": [100], "size_bits": [200], "vq_N": [1600], "vq_n_codewords": [3],
                  "vq_size_bits": [320], "effective_compression_ratio": [1.6]}).to_csv(t31)
    vi = {}
    for n in (10, 20):
        vi[str(n)] = str(tmp_path / f"vi{n}.zarr")
        store.write_store(vi[str(n)], {"policy": np.arange(n * n) % 2}, {"n": n})
    rows = sm.puddle_rows({"table4_3": str(t43), "table3_1": str(t31), "vi": vi})
    coarse, fine = rows["puddle_coarse"], rows["puddle_fine"]
    assert (coarse["vq_N"], coarse["vq_size_bits"], coarse["ratio"]) == (400, 142, 0.71)
    assert coarse["t2"] == (400, 20, 20, None, 3) and coarse["note"].startswith("Table 4.3")
    # alternating actions along x, equal along y (10 is even): x pairs never agree
    assert coarse["p_same"] == pytest.approx(90 / 180)
    assert fine["N"] == 400 and "the finest map" in fine["note"]


def test_scoring_row_reads_the_exported_map_and_the_8d_map(tmp_path):
    from vqmdp.experiments.scoring_vq import blocking8
    from vqmdp.tasks import scoring as ts

    grid = ts.grid_from("coarse")
    b = blocking8(grid)
    (tmp_path / "vq8_map.json").write_text(json.dumps(
        {"grid": grid.to_dict(), "blocking": b.to_dict(), "n_codewords": 4, "n_actions": 73,
         "size_bits": 1234}))
    r = sm.scoring_row({"vq8_map": tmp_path / "vq8_map.json"})
    assert r["N"] == grid.n_states == 72_900 and r["size_bits"] == 72_900 * 7
    assert r["t2"] == (72_900, 6 * 6 * 3 * 3, 5 * 5 * 3 * 3, None, 4)
    assert "P_same not computed" in r["note"] and "p_same" not in r
    policy = np.random.default_rng(4).integers(0, 3, grid.n_states).astype(np.uint8)
    store.write_store(tmp_path / "final" / "store.zarr", {"map": policy.reshape(36, -1)})
    (tmp_path / "vi8.json").write_text(json.dumps({"store": str(tmp_path / "final")}))
    r = sm.scoring_row({"vq8_map": tmp_path / "vq8_map.json", "vi8": tmp_path / "vi8.json"})
    ref = sm.p_same(policy, grid.shape8, (False,) * 4 + (True, True, False, False))
    assert r["p_same"] == ref["p_same"] and 0.3 < r["p_same"] < 0.37   # 3 random actions
