"""The out-of-core 8-D value iteration (``experiments.scoring_vi``) on the coarse grid: it
equals the in-memory sweeps, resumes bitwise after an interruption at any slab, refuses a
checkpoint of other tables, code or settings, and gives the same bits on a Dask cluster."""
import json
import shutil

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from conftest import scoring_coarse_tables
from vqmdp import store
from vqmdp.experiments import scoring as es
from vqmdp.experiments import scoring_vi as sv
from vqmdp.tasks import scoring_sweep as sw

PARTS = {"tables": "t", "code": "c", "config": {"stop": 0}}


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    return scoring_coarse_tables(tmp_path_factory)      # shared: read only


def in_memory(tables_path, sweeps):
    grid, arrays, _ = es.load_tables(tables_path)
    op = sw.Sweep8.from_arrays(grid, arrays)
    V = sw.initial_values(op)
    row = np.arange(op.n_slabs)
    for _ in range(sweeps):
        new = V.copy()
        policy, _, _ = sw.backup_slabs(op, np.arange(op.n_slabs), V, row, new)
        V = new
    return V, policy


def in_memory_modified(tables_path, sweeps, evaluation_sweeps):
    """``sweeps`` sweeps in memory, each of the kind ``next_kind`` gives (an evaluation sweep
    by the codes of the last full one): (values, codes, kinds)."""
    grid, arrays, _ = es.load_tables(tables_path)
    op = sw.Sweep8.from_arrays(grid, arrays)
    V = sw.initial_values(op)
    every = np.arange(op.n_slabs)
    history, policy = [], None
    for n in range(1, sweeps + 1):
        kind = sv.next_kind(history, evaluation_sweeps)
        new = V.copy()
        codes, _, changed = sw.backup_slabs(
            op, every, V, every, new, policy=policy if kind == sv.EVALUATION else None)
        policy = codes
        V = new
        history.append({"sweep": n, "kind": kind, "states_changed": int(changed.sum())})
    return V, policy, [h["kind"] for h in history]


def state(run):
    group = sv._group(run.work, "r")
    n = len(run.history)
    return group[f"values_{n % 2}"][:], group["map"][:]


def test_the_stored_sweeps_equal_the_in_memory_ones(tables, tmp_path):
    run = sv.ScoringVI(tables, tmp_path, PARTS)
    assert run.run(sweeps_now=25) is False
    V, policy = state(run)
    V_ref, policy_ref = in_memory(tables, 25)
    assert_array_equal(V, V_ref)
    assert_array_equal(policy, policy_ref)
    h = run.history
    assert [e["sweep"] for e in h] == list(range(1, 26))
    assert h[0]["delta_steps"] > 100 > h[-1]["delta_steps"] > 0
    # slabs whose inputs did not change were carried over, and the values are the same
    assert sum(e["slabs_skipped"] for e in h) > 0


def test_next_kind_follows_each_full_sweep_by_evaluation_sweeps():
    F, E = sv.FULL, sv.EVALUATION

    def entries(*kinds, changed=1):
        return [{"sweep": n + 1, "kind": k, "states_changed": changed, "delta_steps": 1.0}
                for n, k in enumerate(kinds)]

    assert sv.next_kind([], 3) == F
    assert sv.next_kind(entries(F), 0) == F
    assert sv.next_kind(entries(F), 3) == E
    assert sv.next_kind(entries(F, E, E), 3) == E
    assert sv.next_kind(entries(F, E, E, E), 3) == F
    assert sv.next_kind(entries(F, E, changed=0), 3) == F       # the evaluation converged
    assert sv.next_kind([{"sweep": 1, "states_changed": 5}], 3) == E   # no kind: full
    # the run ends at a full sweep within the stop only
    assert sv.done(entries(F, E) + [dict(entries(F)[0], sweep=3, delta_steps=0.0)], 0.0)
    assert not sv.done([dict(entries(F, E)[1], delta_steps=0.0)], 0.0)


def test_evaluation_sweeps_in_the_store_equal_the_in_memory_ones(tables, tmp_path):
    run = sv.ScoringVI(tables, tmp_path, PARTS)
    assert run.run(sweeps_now=15, evaluation_sweeps=4) is False
    V, policy = state(run)
    V_ref, policy_ref, kinds = in_memory_modified(tables, 15, 4)
    assert_array_equal(V, V_ref)
    assert_array_equal(policy, policy_ref)
    assert [h["kind"] for h in run.history] == kinds
    assert kinds.count(sv.FULL) == 3
    # an evaluation backup is never below a full one: never below the plain sweeps' values
    # after as many sweeps (which are above their fixed point)
    V_plain, _ = in_memory(tables, 15)
    assert (V >= V_plain).all() and (V > V_plain).any()


@pytest.mark.parametrize("fail_at", [1, 2])
def test_an_interrupted_sweep_resumes_bitwise(tables, tmp_path, monkeypatch, fail_at):
    """Kill stand-in: the writer dies after ``fail_at`` batches of sweep 6 (its values chunk
    written, no mark), the run is opened again and finishes the sweeps."""
    run = sv.ScoringVI(tables, tmp_path, PARTS)
    run.run(sweeps_now=5)
    calls = {"n": 0}
    real = sv._write_slabs

    def dying(group, target, work, sweep, slabs, values, *rest):
        calls["n"] += 1
        if calls["n"] == fail_at:
            target[int(slabs[0]):int(slabs[-1]) + 1] = values  # the chunk, not its mark
            raise KeyboardInterrupt("killed")
        return real(group, target, work, sweep, slabs, values, *rest)

    monkeypatch.setattr(sv, "_write_slabs", dying)
    sv.BATCH_STATES, old = 1, sv.BATCH_STATES   # one chunk a batch: several batches a sweep
    try:
        with pytest.raises(KeyboardInterrupt):
            sv.ScoringVI(tables, tmp_path, PARTS).run(sweeps_now=3)
        monkeypatch.setattr(sv, "_write_slabs", real)
        again = sv.ScoringVI(tables, tmp_path, PARTS)
        assert len(again.history) == 5 and 0 < len(again.pending(6)) < again.op.n_slabs or \
            fail_at == 1
        again.run(sweeps_now=3)
    finally:
        sv.BATCH_STATES = old
    V, policy = state(again)
    V_ref, policy_ref = in_memory(tables, 8)
    assert len(again.history) == 8
    assert_array_equal(V, V_ref)
    assert_array_equal(policy, policy_ref)


def test_an_interrupted_evaluation_sweep_resumes_bitwise(tables, tmp_path, monkeypatch):
    """The writer dies in the middle of sweep 4, an evaluation sweep; the resumed run does
    it as one (the kind comes from the finished sweeps) and ends as an uninterrupted run."""
    run = sv.ScoringVI(tables, tmp_path, PARTS)
    run.run(sweeps_now=3, evaluation_sweeps=3)
    assert sv.next_kind(run.history, 3) == sv.EVALUATION
    calls, real = {"n": 0}, sv._write_slabs

    def dying(group, target, work, sweep, slabs, values, *rest):
        calls["n"] += 1
        if calls["n"] == 2:
            target[int(slabs[0]):int(slabs[-1]) + 1] = values
            raise KeyboardInterrupt("killed")
        return real(group, target, work, sweep, slabs, values, *rest)

    monkeypatch.setattr(sv, "_write_slabs", dying)
    sv.BATCH_STATES, old = 1, sv.BATCH_STATES
    try:
        with pytest.raises(KeyboardInterrupt):
            sv.ScoringVI(tables, tmp_path, PARTS).run(sweeps_now=2, evaluation_sweeps=3)
        monkeypatch.setattr(sv, "_write_slabs", real)
        again = sv.ScoringVI(tables, tmp_path, PARTS)
        assert len(again.history) == 3 and 0 < len(again.pending(4)) < again.op.n_slabs
        again.run(sweeps_now=5, evaluation_sweeps=3)
    finally:
        sv.BATCH_STATES = old
    V, policy = state(again)
    V_ref, policy_ref, kinds = in_memory_modified(tables, 8, 3)
    assert [h["kind"] for h in again.history] == kinds
    assert_array_equal(V, V_ref)
    assert_array_equal(policy, policy_ref)


def test_a_checkpoint_of_other_code_is_refused_until_restart(tables, tmp_path):
    sv.ScoringVI(tables, tmp_path, PARTS).run(sweeps_now=2)
    other = dict(PARTS, code="other")
    with pytest.raises(sv.CheckpointMismatch, match="other code"):
        sv.ScoringVI(tables, tmp_path, other)
    with pytest.raises(sv.CheckpointMismatch, match="other config, tables"):
        sv.ScoringVI(tables, tmp_path, dict(PARTS, tables="x", config={}))
    fresh = sv.ScoringVI(tables, tmp_path, other, restart=True)
    assert fresh.history == [] and len(fresh.pending(1)) == fresh.op.n_slabs


def test_the_job_finishes_writes_its_manifest_and_reuses_a_finished_store(tables, tmp_path):
    manifest = tmp_path / "vi8.json"
    out = sv.value_iterate8(tables, tmp_path / "store", manifest, PARTS, stop_delta_steps=50.0)
    assert json.loads(manifest.read_text()) == out
    assert out["delta_steps"] <= 50.0 and out["sweeps"] > 2
    assert not (tmp_path / "store" / sv.WORK_NAME).exists()
    V_ref, policy_ref = in_memory(tables, out["sweeps"])
    assert_array_equal(es.read_values(manifest), V_ref.ravel())
    assert_array_equal(es.read_map(manifest), policy_ref.ravel())
    again = sv.value_iterate8(tables, tmp_path / "store", manifest, PARTS, stop_delta_steps=50.0)
    assert again["sweeps"] == out["sweeps"]
    report = store.verify_store(tmp_path / "store" / "vi8" / "store.zarr")
    assert report and all(status == "ok" for _, _, status in report)
    # a smaller stop goes on from the finished sweeps
    on = sv.value_iterate8(tables, tmp_path / "store", manifest, PARTS, stop_delta_steps=20.0)
    assert on["sweeps"] > out["sweeps"] and on["delta_steps"] <= 20.0
    V_ref, policy_ref = in_memory(tables, on["sweeps"])
    assert_array_equal(es.read_values(manifest), V_ref.ravel())
    assert_array_equal(es.read_map(manifest), policy_ref.ravel())


def test_a_dask_cluster_of_two_workers_gives_the_same_bits(tables, tmp_path):
    distributed = pytest.importorskip("distributed")
    here = sv.ScoringVI(tables, tmp_path / "here", PARTS)
    here.run(sweeps_now=12, evaluation_sweeps=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        there = sv.ScoringVI(tables, tmp_path / "there", PARTS)
        there.run(sweeps_now=12, client=client, slabs_per_task=1, evaluation_sweeps=3)
    V_here, map_here = state(here)
    V_there, map_there = state(there)
    assert_array_equal(V_here, V_there)
    assert_array_equal(map_here, map_there)
    assert [h["delta_steps"] for h in here.history] == [h["delta_steps"] for h in there.history]
    assert [h["kind"] for h in there.history].count(sv.EVALUATION) == 9


def test_a_damaged_chunk_is_named(tables, tmp_path):
    run = sv.ScoringVI(tables, tmp_path, PARTS)
    run.run(sweeps_now=1)
    chunk = next(p for p in (run.work / "store.zarr" / "values_1").rglob("*")
                 if p.is_file() and p.name != "zarr.json")
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk.write_bytes(bytes(data))
    with pytest.raises(store.StoreError, match="values_1"):
        run.run(sweeps_now=1)
    shutil.rmtree(run.work)


def test_inspect_shows_where_the_run_stands(tables, tmp_path, capsys):
    from vqmdp import cli

    run = sv.ScoringVI(tables, tmp_path, PARTS)
    run.run(sweeps_now=2)
    assert cli.main(["inspect", str(run.work)]) == 0
    out = capsys.readouterr().out
    assert "kind: scoring_vi8_work" in out and "sweeps finished: 2" in out
    assert f"sweep 3 in progress: 0 of {run.op.n_slabs} slabs done" in out
    assert f"delta {run.history[1]['delta_steps']:>8.2f} steps" in out


def test_tables_rebuilt_with_the_same_content_have_the_same_identity(tables, tmp_path):
    """A rebuild (Snakemake reruns the tables job after an edit elsewhere) keeps the sweeps'
    checkpoint: the identity is what the backup reads, not when or how fast it was made."""
    again = tmp_path / "tables.zarr"
    es.build_tables("coarse", again, tmp_path / "t.csv", tmp_path / "s.csv", 4000, 2000, 0.01,
                    0, 100)
    assert store.read_attrs(again)["created"] >= store.read_attrs(tables)["created"]
    assert sv.operator_identity(again) == sv.operator_identity(tables)
    other = tmp_path / "other.zarr"
    es.build_tables("coarse", other, tmp_path / "t.csv", tmp_path / "s.csv", 4000, 2000, 0.01,
                    0, 100, reverse_test="literal")
    ident = sv.operator_identity(other)
    assert ident["operator_sha256"] != sv.operator_identity(tables)["operator_sha256"]
    assert ident["tables"]["reverse_test"] == "literal"
