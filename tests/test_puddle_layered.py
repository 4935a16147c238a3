"""vqmdp.experiments.puddle_layered (Sec. 4.3.3-4.4): Fig. 4.15, Tables 4.2 and 4.3.

Selection logic on hand-made tables; ``tune`` (Table 4.3's N_c search) end to end on the
N = 10^2 -> 20^2 pair with a small evaluation; ``dlvq`` on hand-built inputs.
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_array_equal

from vqmdp import store
from vqmdp.experiments import puddle_layered, puddle_vq, puddle_vqvi
from vqmdp.mdp.stored import save_mdp
from vqmdp.sim import puddle as sim
from vqmdp.vq import multilayer
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap
from vqmdp.vq.vqvi import METHODS, vq_value_iteration


def bits(k):
    """ceil(log2 k), 0 for a single symbol (Eq. 3.18 with N_c = 1)."""
    return int(np.ceil(np.log2(k))) if k > 1 else 0


def ref_dlvq_bits(vqmap: VQMap, n_actions=4):
    """Eq. 4.9-4.11 by brute force: omega cut uniformly at every vector length (Eq. 4.12),
    the codebook cut into its columns (Eq. 4.13); each table kept plain unless smaller cut."""
    omega, cb = vqmap.omega, vqmap.codebook
    Nv, Nc = omega.size, cb.shape[0]
    best_omega = Nv * bits(Nc)
    for w in range(1, Nv + 1):
        if Nv % w:
            continue
        K = len({tuple(r) for r in omega.reshape(Nv // w, w)})
        best_omega = min(best_omega, (Nv // w) * bits(K) + K * w * bits(Nc))
    Ne = cb.shape[1]
    K = len({tuple(col) for col in cb.T})
    best_cb = min(Nc * Ne * bits(n_actions), Ne * bits(K) + K * Nc * bits(n_actions))
    return best_omega + best_cb


def test_ref_dlvq_bits_matches_fig_4_13():
    """Fig. 4.13: a 3 x 20 codebook with 7 distinct columns takes 60 + 42 = 102 bit."""
    rng = np.random.default_rng(0)
    cols = rng.integers(0, 4, (7, 3))
    while len({tuple(c) for c in cols}) < 7:
        cols = rng.integers(0, 4, (7, 3))
    pick = np.concatenate([np.arange(7), rng.integers(0, 7, 13)])
    cb = cols[pick].T                                         # (3, 20)
    vm = VQMap(np.zeros(20, int), cb, Blocking((20, 20), (1, 20)), 4)
    # omega (all zeros) cut into 20 vectors of one entry: 20 x 0 bit + 1 codeword x 2 bit
    assert ref_dlvq_bits(vm) == 2 + 102
    layered = multilayer.layered_vqmap(vm, 2)
    assert layered.codebook.size_bits == 102 and layered.omega.size_bits == 2
    assert layered.size_bits == ref_dlvq_bits(vm)


# ----------------------------------------------------------------------------- Table 4.2
def _plain():
    return pd.DataFrame({"N": [1600, 100, 6400, 400], "size_bits": [3200, 200, 12_800, 800],
                         "minus_J_steps": [20.51, 21.29, 20.3, 20.87],
                         "minus_J_stderr": 0.01, "capped_runs": 0})


DLVQ_COLUMNS = ["N", "n_codewords", "method", "size_bits", "dlvq_size_bits", "minus_J_steps",
                "capped_runs"]


def _dlvq_csvs(tmp_path):
    rows400 = [(400, 2, "free", 100, 90, 22.0, 0),          # worse than 21.29
               (400, 3, "monotone", 160, 142, 21.29, 0),    # equal -J qualifies ...
               (400, 4, "free", 160, 130, 21.0, 0),         # ... tied on size, better -J: chosen
               (400, 5, "free", 200, 100, 20.9, 0)]         # smaller DLVQ, larger VQ map
    rows1600 = [(1600, 2, "free", 50, 40, 20.0, 0),         # smallest for 400 (not for 100)
                (1600, 4, "monotone", 400, 326, 20.86, 0)]
    rows6400 = [(6400, 3, "free", 500, 400, 20.6, 0)]       # worse than 1600's 20.51
    paths = []
    for k, rows in enumerate((rows1600, rows400, rows6400)):
        p = tmp_path / f"dlvq{k}.csv"
        pd.DataFrame(rows, columns=DLVQ_COLUMNS).to_csv(p, index=False)
        paths.append(p)
    return paths


def test_fig4_15_table_and_table4_2(tmp_path):
    plain = _plain()
    fig = puddle_layered.fig4_15_table(_dlvq_csvs(tmp_path), plain, tmp_path / "fig4_15.csv")
    assert (fig["kind"] == "uncompressed").sum() == 4 and (fig["kind"] == "vq_after_vi").sum() == 7
    back = pd.read_csv(tmp_path / "fig4_15.csv")
    assert len(back) == 11
    vq = back[back["kind"] == "vq_after_vi"]
    assert list(zip(vq["N"], vq["n_codewords"])) == sorted(zip(vq["N"], vq["n_codewords"]))

    out = puddle_layered.table4_2(fig, plain, tmp_path / "t42.csv")
    assert_array_equal(out["N"], [100, 400, 1600, 6400])
    r100, r400, r1600, r6400 = (out.iloc[k] for k in range(4))
    assert (r100["vq_N"], r100["vq_n_codewords"], r100["vq_size_bits"],
            r100["dlvq_size_bits"]) == (400, 4, 160, 130)
    assert r100["vq_minus_J_steps"] == 21.0
    assert r100["dlvq_over_vq"] == pytest.approx(130 / 160)
    assert r100["vq_compression_ratio"] == pytest.approx(160 / 200)
    assert r100["dlvq_compression_ratio"] == pytest.approx(130 / 200)
    # 400's candidates come from 1600 only, never from 400 itself or 6400
    assert (r400["vq_N"], r400["vq_n_codewords"], r400["dlvq_size_bits"]) == (1600, 2, 40)
    assert r400["dlvq_compression_ratio"] == pytest.approx(40 / 800)
    # no candidate of the finer map is good enough / no finer map at all
    for r in (r1600, r6400):
        for col in ("vq_N", "vq_n_codewords", "vq_size_bits", "dlvq_size_bits",
                    "dlvq_compression_ratio"):
            assert np.isnan(r[col]), col
    # the thesis's numbers ride along where it has them
    assert (r100["thesis_vq_N"], r100["thesis_vq_n_codewords"], r100["thesis_vq_size_bits"],
            r100["thesis_dlvq_size_bits"]) == (400, 3, 160, 142)
    assert r400["thesis_dlvq_compression_ratio"] == 0.41
    assert r1600["thesis_vq_N"] == 10_000 and r1600["thesis_dlvq_size_bits"] == 2196
    assert np.isnan(r6400["thesis_vq_N"])
    csv = pd.read_csv(tmp_path / "t42.csv")
    assert_array_equal(csv["dlvq_size_bits"].fillna(-1), [130, 40, -1, -1])


# ----------------------------------------------------------------------------- Table 4.3
TUNED_COLUMNS = ["N", "target_N", "target_minus_J_steps", "n_codewords", "size_bits",
                 "before_minus_J_steps", "before_n_runs", "before_capped_runs",
                 "after_minus_J_steps", "best_method", "dlvq_size_bits", "meets_target",
                 "selected"]


def test_table4_3(tmp_path):
    # before value iteration the N_c = 1 ... 3 maps are broken: run from a pilot's 2,500 starts
    t100 = pd.DataFrame([
        (400, 100, 21.29, 1, 40, 250.0, 2500, 900, 40.2, "monotone", 24, False, False),
        (400, 100, 21.29, 2, 100, 240.0, 2500, 800, 40.1, "monotone", 66, False, False),
        (400, 100, 21.29, 3, 160, 190.0, 2500, 700, 21.04, "monotone", 132, True, True),
        (400, 100, 21.29, 4, 200, 191.0, 40000, 650, 20.8, "free", 188, True, False),
    ], columns=TUNED_COLUMNS)
    t400 = pd.DataFrame([
        (1600, 400, 20.87, 1, 80, 700.0, 2500, 7000, 40.7, "monotone", 44, False, False),
        (1600, 400, 20.87, 2, 200, 500.0, 2500, 5000, 39.9, "free", 123, False, False),
        (1600, 400, 20.87, 3, 320, 20.97, 40000, 0, 20.96, "free", 232, False, False),
    ], columns=TUNED_COLUMNS)
    p100, p400 = tmp_path / "n10.csv", tmp_path / "n20.csv"
    t100.to_csv(p100, index=False)
    t400.to_csv(p400, index=False)
    out = puddle_layered.table4_3([p400, p100], _plain(), tmp_path / "t43.csv")
    assert_array_equal(out["N"], [100, 400])          # 1600 and 6400 were not tuned
    a, b = out.iloc[0], out.iloc[1]
    assert a["candidates_tried"] == 4 and b["candidates_tried"] == 3
    assert (a["vq_N"], a["vq_n_codewords"], a["vq_size_bits"], a["dlvq_size_bits"]) == \
        (400, 3, 160, 132)
    assert (a["vq_minus_J_steps"], a["vq_n_runs"], a["vq_capped_runs"]) == (190.0, 2500, 700)
    assert (a["after_vi_minus_J_steps"], a["after_vi_method"]) == (21.04, "monotone")
    assert a["compression_ratio"] == pytest.approx(132 / 200)
    assert (a["size_bits"], a["minus_J_steps"]) == (200, 21.29)
    for col in ("vq_N", "vq_n_codewords", "dlvq_size_bits", "compression_ratio"):
        assert np.isnan(b[col]), col                  # no candidate met 20.87
    # thesis columns: Table 4.3 has no -J before VI for 10^2 ("broken")
    assert (a["thesis_vq_N"], a["thesis_vq_n_codewords"], a["thesis_dlvq_size_bits"]) == \
        (400, 3, 142)
    assert np.isnan(a["thesis_vq_minus_J_steps"]) and a["thesis_after_vi_minus_J_steps"] == 21.29
    assert (b["thesis_vq_N"], b["thesis_vq_minus_J_steps"], b["thesis_compression_ratio"]) == \
        (1600, 20.88, 0.41)
    back = pd.read_csv(tmp_path / "t43.csv")
    assert_array_equal(back["N"], [100, 400])
    assert back["vq_n_codewords"].iloc[0] == 3


# ----------------------------------------------------------------------------- tune end to end
EVAL = {"starts_per_axis": 20, "seed": 7, "max_steps": 300}
LLOYD, SWEEPS, THETA = 20, 30, 1e-6


@pytest.fixture(scope="module")
def finer(stores20):
    """mdp.zarr, vi.zarr and the state-value distortion store of the n = 20 map."""
    return stores20


@pytest.fixture(scope="module")
def independent(finer):
    """c -> (after -J, best method, improved VQ map) recomputed from the library's parts."""
    cache = {}
    model, table = finer["model"], finer["table"]
    blocking = Blocking.horizontal((20, 20))
    starts = sim.start_points(EVAL["starts_per_axis"])

    def get(c):
        if c not in cache:
            start = pnn(table, [c])[c]
            vm = VQMap.from_clustering(lloyd(table, start.codebook, max_iterations=LLOYD)
                                       .clustering, blocking, 4)
            scores = {}
            for m in METHODS:
                res = vq_value_iteration(model, vm, V0=finer["V"], method=m, theta=THETA,
                                         max_sweeps=SWEEPS)
                ev = sim.evaluate(res.vqmap.to_policy(), 20, starts, seed=EVAL["seed"],
                                  max_steps=EVAL["max_steps"]).summary()
                scores[m] = (ev["minus_J_steps"], res.vqmap)
            best = min(METHODS, key=lambda m: scores[m][0])     # ties to 'free', listed first
            cache[c] = (scores[best][0], best, scores[best][1])
        return cache[c]
    return get


def documented_search(grid, meets):
    """Ascending grid until one meets, then bisection between the last failure (or 0) and it."""
    tried, failing, meeting = [], 0, None
    for c in grid:
        tried.append(c)
        if meets(c):
            meeting = c
            break
        failing = c
    if meeting is not None:
        lo, hi = failing, meeting
        while hi - lo > 1:
            mid = (lo + hi) // 2
            tried.append(mid)
            if meets(mid):
                hi = mid
            else:
                lo = mid
    return tried


REAL_CANDIDATE = puddle_layered._candidate


class Killed(Exception):
    """Stands for the job being killed between two candidates."""


def _run_tune(finer, tmp, target, grid, monkeypatch, fail_after=None, name="n10"):
    target_path = tmp / f"{name}_target.json"
    target_path.write_text(json.dumps({"n": 10, "N": 100, "minus_J_steps": target}))
    tried = []
    real = REAL_CANDIDATE

    def recording(model, V, table, blocking, c, *args):
        if fail_after is not None and len(tried) == fail_after:
            raise Killed(c)
        tried.append(c)
        return real(model, V, table, blocking, c, *args)

    monkeypatch.setattr(puddle_layered, "_candidate", recording)
    out, csv = tmp / f"{name}.zarr", tmp / f"{name}.csv"
    df = puddle_layered.tune(finer["mdp"], finer["vi"], finer["dist"], target_path, out, csv,
                             grid, LLOYD, SWEEPS, THETA, n_layers=2, **EVAL)
    return df, tried, out, csv


@pytest.mark.parametrize("target, grid", [(20.8, [1, 2, 4, 8, 16]),   # bisection 4 .. 8
                                          (21.1, [4, 8, 16])])        # first meets: 0 .. 4
def test_tune_search_selection_and_store(finer, independent, tmp_path, monkeypatch, target, grid):
    df, tried, out, csv = _run_tune(finer, tmp_path, target, grid, monkeypatch)
    meets = lambda c: independent(c)[0] <= target                      # noqa: E731
    assert tried == documented_search(grid, meets)
    assert set(tried) - set(grid), "the target must make the search bisect off the grid"
    assert sorted(tried) == list(df["n_codewords"])                     # each tried once
    assert (df["N"] == 400).all() and (df["target_N"] == 100).all()
    assert (df["target_minus_J_steps"] == target).all()
    for _, row in df.iterrows():
        c = int(row["n_codewords"])
        J, method, vm = independent(c)
        assert row["after_minus_J_steps"] == pytest.approx(J, rel=1e-12)
        assert row["best_method"] == method
        assert bool(row["meets_target"]) == (J <= target)
        assert row["size_bits"] == 20 * bits(c) + 20 * c * 2
        assert row["dlvq_size_bits"] == ref_dlvq_bits(vm)
    ok = df[df["meets_target"]]
    assert len(ok)
    best = ok.sort_values(["dlvq_size_bits", "n_codewords"]).iloc[0]
    assert df["selected"].sum() == 1
    assert int(df[df["selected"]]["n_codewords"].iloc[0]) == int(best["n_codewords"])
    # the output store: the selected VQ map and its DLVQ bytes, which decode to the same policy
    arrays, attrs = store.read_store(out)
    sel = int(best["n_codewords"])
    assert attrs["selected"] == sel and attrs["target"] == 100 and attrs["n"] == 20
    assert attrs["target_minus_J_steps"] == target
    _, _, vm = independent(sel)
    assert_array_equal(arrays[f"omega_{sel}"], vm.omega)
    assert_array_equal(arrays[f"codebook_{sel}"], vm.codebook)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    assert blocking == Blocking.horizontal((20, 20)) and attrs["n_actions"] == 4
    table = multilayer.frombytes(arrays["dlvq_bits"].tobytes(), attrs["structure"])
    assert table.size_bits == int(best["dlvq_size_bits"])
    assert len(arrays["dlvq_bits"]) == -(-table.size_bits // 8)
    assert_array_equal(table.lookup(np.arange(400)), vm.to_policy())
    assert [r["n_codewords"] for r in attrs["summary"]] == sorted(tried)
    # the CSV is the table returned; the checkpoint is gone
    back = pd.read_csv(csv)
    assert_array_equal(back["n_codewords"], df["n_codewords"])
    assert_array_equal(back["selected"], df["selected"])
    assert not (tmp_path / ".n10.zarr.checkpoint").exists()


@pytest.mark.parametrize("dlvq_bits, selected", [({3: 500, 4: 300}, 4),   # fewer N_c, larger
                                                  ({3: 300, 4: 300}, 3)])  # a tie: fewer N_c
def test_tune_selects_the_smallest_dlvq_map(finer, tmp_path, monkeypatch, dlvq_bits, selected):
    """Fake candidates with chosen -J and DLVQ sizes: the search and the selection alone."""
    minus_J = {1: 30.0, 2: 25.0, 3: 20.0, 4: 20.5, 8: 19.0}
    calls = []

    def fake(model, V, table, blocking, c, *args):
        calls.append(c)
        rng = np.random.default_rng(c)
        vm = VQMap(rng.integers(0, c, blocking.n_vectors), rng.integers(0, 4, (c, 20)),
                   blocking, 4)
        row = {"n_codewords": c, "size_bits": vm.size_bits, "before_minus_J_steps": 99.0,
               "before_capped_runs": 0, "best_method": "free",
               "after_minus_J_steps": minus_J[c], "dlvq_size_bits": dlvq_bits.get(c, 900)}
        return row, vm, multilayer.layered_vqmap(vm, 2)

    monkeypatch.setattr(puddle_layered, "_candidate", fake)
    target_path = tmp_path / "target.json"
    target_path.write_text(json.dumps({"N": 100, "minus_J_steps": 21.0}))
    df = puddle_layered.tune(finer["mdp"], finer["vi"], finer["dist"], target_path,
                             tmp_path / "t.zarr", tmp_path / "t.csv", [8, 2, 4, 2], LLOYD,
                             SWEEPS, THETA, n_layers=2, **EVAL)
    assert calls == [2, 4, 3]                # grid sorted and deduplicated; 8 never needed
    assert list(df["meets_target"]) == [False, True, True]
    assert list(df.loc[df["selected"], "n_codewords"]) == [selected]
    arrays, attrs = store.read_store(tmp_path / "t.zarr")
    assert attrs["selected"] == selected
    rng = np.random.default_rng(selected)
    blocking = Blocking.horizontal((20, 20))
    vm = VQMap(rng.integers(0, selected, 20), rng.integers(0, 4, (selected, 20)), blocking, 4)
    table = multilayer.frombytes(arrays["dlvq_bits"].tobytes(), attrs["structure"])
    assert_array_equal(table.lookup(np.arange(400)), vm.to_policy())


def test_tune_first_candidate_meets(finer, tmp_path, monkeypatch):
    df, tried, out, _ = _run_tune(finer, tmp_path, 1000.0, [1, 2, 4], monkeypatch)
    assert tried == [1]
    assert df["selected"].tolist() == [True]
    assert store.read_attrs(out)["selected"] == 1


def test_tune_no_candidate_meets(finer, tmp_path, monkeypatch):
    df, tried, out, csv = _run_tune(finer, tmp_path, 5.0, [1, 3, 64], monkeypatch)
    assert tried == [1, 3]                            # 64 > N_nu = 20 is dropped from the grid
    assert not df["meets_target"].any() and not df["selected"].any()
    arrays, attrs = store.read_store(out)
    assert attrs["selected"] is None and attrs["structure"] == {}
    assert "dlvq_bits" not in arrays
    assert not pd.read_csv(csv)["selected"].any()


def test_tune_with_no_candidate_in_range(finer, tmp_path, monkeypatch):
    try:
        df, tried, out, _ = _run_tune(finer, tmp_path, 21.0, [64, 128], monkeypatch)
    except ValueError as err:
        assert "n_codewords" in str(err)
        return
    assert tried == [] and len(df) == 0
    assert store.read_attrs(out)["selected"] is None


def test_tune_resumes_from_its_checkpoint(finer, tmp_path, monkeypatch):
    target, grid = 20.8, [1, 2, 4, 8, 16]
    full, tried_full, _, full_csv = _run_tune(finer, tmp_path, target, grid, monkeypatch,
                                              name="full")
    assert len(tried_full) >= 4
    with pytest.raises(Killed):
        _run_tune(finer, tmp_path, target, grid, monkeypatch, fail_after=3, name="cut")
    assert (tmp_path / ".cut.zarr.checkpoint").is_dir()
    resumed, tried_again, _, cut_csv = _run_tune(finer, tmp_path, target, grid, monkeypatch,
                                                 name="cut")
    assert tried_again == tried_full[3:]              # the first three came from the checkpoint
    pd.testing.assert_frame_equal(pd.read_csv(cut_csv), pd.read_csv(full_csv))
    assert not (tmp_path / ".cut.zarr.checkpoint").exists()


# ----------------------------------------------------------------------------- dlvq
def _vq_value_iterated(tmp_path, model10, vi10, n_codewords):
    """The 10^2 map's stores, its state-value VQ maps of ``n_codewords`` and their VQ value
    iteration, in tmp_path: mdp.zarr, vi.zarr, d.zarr, vq.zarr, vqvi.zarr."""
    res = vi10[0]
    mdp_path, vi_path = tmp_path / "mdp.zarr", tmp_path / "vi.zarr"
    save_mdp(mdp_path, model10)
    store.write_store(vi_path, {"V": res.V, "policy": res.policy.astype(np.uint8),
                                "terminal": model10.terminal}, {"n": 10})
    puddle_vq.distortions(mdp_path, vi_path, tmp_path / "d.zarr", "state_value", 10, 1)
    puddle_vq.cluster(tmp_path / "d.zarr", tmp_path / "vq.zarr", n_codewords, 20)
    puddle_vqvi.vq_value_iterate(mdp_path, vi_path, tmp_path / "vq.zarr", tmp_path / "vqvi.zarr",
                                 max_sweeps=20, theta=1e-6)


def test_dlvq_on_hand_built_inputs(tmp_path, model10, vi10):
    _vq_value_iterated(tmp_path, model10, vi10, [1, 2, 3, 4])
    # -J of each map after each algorithm: 1 free better, 2 monotone better, 3 a tie (goes to
    # free), 4 monotone lower but free marked better (as a pilot may rank them): dlvq takes
    # the row evaluate_vqvi marks ``better``
    scores = {(1, "free"): 30.0, (1, "monotone"): 31.0, (2, "free"): 25.0, (2, "monotone"): 24.0,
              (3, "free"): 22.5, (3, "monotone"): 22.5, (4, "free"): 23.0, (4, "monotone"): 21.5}
    capped = {k: 10 * k[0] + (k[1] == "monotone") for k in scores}
    better = {(c, min(METHODS, key=lambda m: (scores[(c, m)], m != "free"))) for c in (1, 2, 3, 4)}
    better ^= {(4, "free"), (4, "monotone")}   # at 4 evaluate_vqvi's pilot ranked free better
    ev = pd.DataFrame([{"N": 100, "n_codewords": c, "method": m, "size_bits": 0, "sweeps": 1,
                        "converged": True, "better": (c, m) in better, "minus_J_steps": J,
                        "minus_J_stderr": 0.1, "capped_runs": capped[(c, m)]}
                       for (c, m), J in scores.items()])
    ev.to_csv(tmp_path / "vqvi_evaluation.csv", index=False)
    df = puddle_layered.dlvq(tmp_path / "vq.zarr", tmp_path / "vqvi.zarr",
                             tmp_path / "vqvi_evaluation.csv", tmp_path / "dlvq.zarr",
                             tmp_path / "dlvq.csv", n_layers=2)
    assert list(df["n_codewords"]) == [1, 2, 3, 4]
    assert list(df["method"]) == ["free", "monotone", "free", "free"]   # the ``better`` rows
    assert list(df["minus_J_steps"]) == [30.0, 24.0, 22.5, 23.0]
    assert list(df["capped_runs"]) == [10, 21, 30, 40]
    assert (df["N"] == 100).all()
    before = puddle_vq.load_vqmaps(tmp_path / "vq.zarr")
    arrays, attrs = store.read_store(tmp_path / "dlvq.zarr")
    assert attrs["n"] == 10 and attrs["n_layers"] == 2
    for _, row in df.iterrows():
        c, m = int(row["n_codewords"]), row["method"]
        improved = VQMap(before[c].omega, store.read_array(tmp_path / "vqvi.zarr",
                                                           f"codebook_{m}_{c}"),
                         before[c].blocking, 4)
        assert row["size_bits"] == improved.size_bits == 10 * bits(c) + 10 * c * 2
        assert row["dlvq_size_bits"] == ref_dlvq_bits(improved) <= improved.size_bits
        assert row["dlvq_omega_bits"] + row["dlvq_codebook_bits"] == row["dlvq_size_bits"]
        table = multilayer.frombytes(arrays[f"bits_{c}"].tobytes(), attrs["structures"][str(c)])
        assert table.size_bits == row["dlvq_size_bits"]
        assert_array_equal(table.lookup(np.arange(100)), improved.to_policy())
    assert [r["n_codewords"] for r in attrs["summary"]] == [1, 2, 3, 4]
    back = pd.read_csv(tmp_path / "dlvq.csv")
    assert_array_equal(back["dlvq_size_bits"], df["dlvq_size_bits"])


def test_vqvi_evaluation_runs_each_distinct_map_once(tmp_path, model10, vi10, monkeypatch):
    """Fig. 4.6's rows: each (N_c, method) map run from the starts, as sim.evaluate runs it;
    a codebook both algorithms end on is run once (the same map, starts and seed)."""
    _vq_value_iterated(tmp_path, model10, vi10, [1, 2, 3, 4, 6])
    real, calls = sim.evaluate, []
    monkeypatch.setattr(sim, "evaluate", lambda *a, **k: calls.append(1) or real(*a, **k))
    df = puddle_vqvi.evaluate_vqvi(tmp_path / "vq.zarr", tmp_path / "vqvi.zarr",
                                   tmp_path / "ev.csv", starts_per_axis=40, seed=3, max_steps=300)
    before = puddle_vq.load_vqmaps(tmp_path / "vq.zarr")
    codebooks = {(c, m): store.read_array(tmp_path / "vqvi.zarr", f"codebook_{m}_{c}")
                 for c in before for m in METHODS}
    assert len(calls) == len({(c, cb.tobytes()) for (c, _), cb in codebooks.items()})
    assert len(df) == 2 * len(before)
    for _, row in df.iterrows():
        c, m = int(row["n_codewords"]), row["method"]
        vqmap = VQMap(before[c].omega, codebooks[(c, m)], before[c].blocking, 4)
        ev = real(vqmap.to_policy(), 10, sim.start_points(40), seed=3, max_steps=300).summary()
        assert row["minus_J_steps"] == ev["minus_J_steps"] and row["capped_runs"] == ev["capped_runs"]
    # without a pilot every map runs every start; the better is the lower -J, ties to free
    for c, g in df.groupby("n_codewords"):
        J = dict(zip(g["method"], g["minus_J_steps"]))
        assert list(g[g["better"]]["method"]) == [min(METHODS, key=lambda m: (J[m], m != "free"))]


def test_vqvi_evaluation_with_a_pilot_runs_only_the_better_map_fully(tmp_path, model10, vi10):
    """With puddle.vq.pilot the two algorithms' maps are ranked on the pilot's starts and
    only the better runs every start; the other's row is its pilot's runs."""
    _vq_value_iterated(tmp_path, model10, vi10, [1, 2, 3, 4, 6])
    run = {"starts_per_axis": 40, "seed": 3, "max_steps": 300}
    pilot = {"stride": 4, "max_capped_share": 0.5}
    df = puddle_vqvi.evaluate_vqvi(tmp_path / "vq.zarr", tmp_path / "vqvi.zarr",
                                   tmp_path / "ev.csv", **run, pilot=pilot)
    before = puddle_vq.load_vqmaps(tmp_path / "vq.zarr")
    idx = sim.pilot_indices(40, 4)
    lost = 0
    for c, g in df.groupby("n_codewords"):
        full = {}
        for m in METHODS:
            vqmap = VQMap(before[c].omega, store.read_array(tmp_path / "vqvi.zarr",
                                                            f"codebook_{m}_{c}"), before[c].blocking, 4)
            full[m] = (vqmap.codebook.tobytes(), sim.evaluate(vqmap.to_policy(), 10,
                                                              sim.start_points(40), seed=3,
                                                              max_steps=300))
        J = {m: -ev.return_reached[idx].mean() for m, (_, ev) in full.items()}
        same = full["free"][0] == full["monotone"][0]
        best = "free" if same else min(METHODS, key=lambda m: (J[m], m != "free"))
        assert list(g[g["better"]]["method"]) == [best]
        for _, row in g.iterrows():
            ev = full[row["method"]][1]
            if row["method"] == best or same:
                whole = ev.capped[idx].mean() <= pilot["max_capped_share"]
                assert row["n_runs"] == (1600 if whole else 100)
                assert row["minus_J_steps"] == (ev.summary()["minus_J_steps"] if whole
                                                else J[row["method"]])
            else:
                lost += 1
                assert row["n_runs"] == 100 and row["minus_J_steps"] == J[row["method"]]
                assert row["capped_runs"] == ev.capped[idx].sum()
    assert lost, "some N_c must have two different maps"


def test_vq_evaluations_run_a_broken_map_from_its_pilot(tmp_path, model10, vi10):
    """puddle.vq.pilot: a VQ map whose pilot (every 4th start per axis) caps more than 1 % of
    its runs is reported from the pilot's starts (n_runs 100 of 1,600), as sim.evaluate runs
    them; every other map is the evaluation from all the starts."""
    _vq_value_iterated(tmp_path, model10, vi10, [1, 2, 3, 6])
    run = {"starts_per_axis": 40, "seed": 3, "max_steps": 300}
    pilot = {"stride": 4, "max_capped_share": 0.01}
    plain = puddle_vq.evaluate(tmp_path / "vq.zarr", tmp_path / "all.csv", **run)
    got = puddle_vq.evaluate(tmp_path / "vq.zarr", tmp_path / "piloted.csv", **run, pilot=pilot)
    idx = sim.pilot_indices(40, 4)
    broken = []
    for (c, vqmap), row, whole in zip(puddle_vq.load_vqmaps(tmp_path / "vq.zarr").items(),
                                      got.to_dict("records"), plain.to_dict("records")):
        full = sim.evaluate(vqmap.to_policy(), 10, sim.start_points(40), seed=3, max_steps=300)
        if full.capped[idx].mean() > 0.01:
            broken.append(c)
            assert row["n_runs"] == 100 and row["capped_runs"] == full.capped[idx].sum()
            assert row["minus_J_steps"] == -full.return_reached[idx].mean()
        else:
            assert row == whole and row["n_runs"] == 1600
    assert broken and len(broken) < 4, broken
    after = puddle_vqvi.evaluate_vqvi(tmp_path / "vq.zarr", tmp_path / "vqvi.zarr",
                                      tmp_path / "after.csv", **run, pilot=pilot)
    assert set(after["n_runs"]) <= {100, 1600}
    piloted = after[(after["n_runs"] == 100) & after["better"]]   # the others: beaten on the pilot
    assert (piloted["capped_runs"] > 1).all()


def test_fig4_6_table_draws_the_better_rows(tmp_path):
    """Fig. 4.6's table: each VQ map before, both algorithms after, and 'best' the row
    evaluate_vqvi marks ``better`` (here at N_c = 2 the higher -J, as a pilot may rank it)."""
    vq = pd.DataFrame([{"N": 100, "w_x": 10, "w_y": 1, "distortion": "state_value",
                        "n_codewords": c, "size_bits": 100 * c, "minus_J_steps": 30.0 - c,
                        "n_runs": 1000, "capped_runs": 0} for c in (1, 2)]
                      + [{"N": 100, "w_x": 1, "w_y": 10, "distortion": "state_value",
                          "n_codewords": 1, "size_bits": 7, "minus_J_steps": 99.0,
                          "n_runs": 1000, "capped_runs": 0}])
    after = pd.DataFrame([{"N": 100, "n_codewords": c, "method": m, "sweeps": 3,
                           "converged": True, "better": better, "minus_J_steps": J,
                           "n_runs": runs, "capped_runs": 0}
                          for c, m, better, J, runs in [(1, "free", False, 25.0, 100),
                                                        (1, "monotone", True, 24.0, 1000),
                                                        (2, "free", True, 23.5, 1000),
                                                        (2, "monotone", False, 23.4, 100)]])
    after.to_csv(tmp_path / "after.csv", index=False)
    wide = puddle_vqvi.vqvi_table(vq, [tmp_path / "after.csv"], tmp_path / "fig4_6.csv")
    assert list(wide["n_codewords"]) == [1, 2]
    assert list(wide["before_minus_J_steps"]) == [29.0, 28.0]
    assert list(wide["best_method"]) == ["monotone", "free"]
    assert list(wide["best_minus_J_steps"]) == [24.0, 23.5]
    assert list(wide["free_n_runs"]) == [100, 1000]
    assert_array_equal(pd.read_csv(tmp_path / "fig4_6.csv")["best_method"], wide["best_method"])
