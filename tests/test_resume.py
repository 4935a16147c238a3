"""Long jobs survive SIGKILL: value iteration and Lloyd clustering resume from the checkpoint
beside their output and end bitwise equal to an uninterrupted run; a changed parameter
starts afresh; a damaged checkpoint is discarded."""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vqmdp import store
from vqmdp.checkpoint import Checkpoint, ResumableSweeps, fingerprint, resumable_steps
from vqmdp.experiments import puddle as exp
from vqmdp.experiments import puddle_vq
from vqmdp.vq.blocking import Blocking

VI = dict(theta=1e-12, max_sweeps=10_000, order="ascending")


def _spawn(call: str):
    code = f"import json, sys\n{call}\n"
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)


def _kill_after_checkpoint(proc, checkpoint_dir, extra_seconds, timeout=120.0):
    """SIGKILL once the job has saved a checkpoint and ``extra_seconds`` more have passed
    (so the kill lands anywhere: in a sweep, in a save, or after the end)."""
    t0 = time.monotonic()
    while not (checkpoint_dir / "latest").exists():
        if proc.poll() is not None or time.monotonic() - t0 > timeout:
            break
        time.sleep(0.01)
    time.sleep(extra_seconds)
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        return True
    return False


@pytest.fixture(scope="module")
def mdp_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("vi") / "mdp.zarr"
    exp.transitions(200, path, eta=1e-7, renormalise=True, reward_points_per_axis=2)
    return path


@pytest.fixture(scope="module")
def vi_reference(mdp_store, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "vi.zarr"
    exp.value_iterate(mdp_store, out, **VI, checkpoint_every_sweeps=1,
                      checkpoint_every_seconds=None)
    return store.read_store(out)[0]


def _vi_call(mdp, out, **kw):
    args = {**VI, **kw}
    return (f"from vqmdp.experiments.puddle import value_iterate\n"
            f"value_iterate({str(mdp)!r}, {str(out)!r}, **json.loads({json.dumps(json.dumps(args))}),"
            f" checkpoint_every_sweeps=1, checkpoint_every_seconds=None)")


# by default one kill right after the first checkpoint (always during the sweeps); with -m slow
# kills at random moments after it, some of which land in a save or after the end
ONE_KILL = pytest.param("one", id="one_kill")
RANDOM_KILLS = pytest.param("random", id="random_kills", marks=pytest.mark.slow)


def _delays(kind, n, scale, seed, must_resume):
    """Seconds from the first checkpoint to each kill, and how many kills must land before the
    end (the one kill always does)."""
    if kind == "one":
        return [0.0], 1
    rng = np.random.default_rng(seed)
    return [float(rng.uniform(0.0, scale)) for _ in range(n)], must_resume


@pytest.mark.parametrize("kills", [ONE_KILL, RANDOM_KILLS])
def test_value_iteration_resumes_bitwise_after_sigkill(kills, mdp_store, vi_reference, tmp_path):
    delays, must_resume = _delays(kills, 4, 0.4, 7, must_resume=2)
    resumed = 0
    for k, delay in enumerate(delays):
        out = tmp_path / f"vi{k}.zarr"
        proc = _spawn(_vi_call(mdp_store, out))
        killed = _kill_after_checkpoint(proc, tmp_path / f".vi{k}.zarr.checkpoint", delay)
        exp.value_iterate(mdp_store, out, **VI, checkpoint_every_sweeps=1,
                          checkpoint_every_seconds=None)
        arrays, attrs = store.read_store(out)
        for name in ("V", "policy", "residuals", "map_bytes"):
            assert_array_equal(arrays[name], vi_reference[name], err_msg=name)
        assert not (tmp_path / f".vi{k}.zarr.checkpoint").exists()
        resumed += killed and attrs["resumed_after_sweep"] > 0
    assert resumed >= must_resume, "too few kills landed during the sweeps to test resuming"


def test_changed_parameter_starts_afresh(mdp_store, tmp_path):
    out = tmp_path / "vi.zarr"
    proc = _spawn(_vi_call(mdp_store, out))
    assert _kill_after_checkpoint(proc, tmp_path / ".vi.zarr.checkpoint", 0.0)
    assert (tmp_path / ".vi.zarr.checkpoint" / "latest").exists()
    exp.value_iterate(mdp_store, out, **{**VI, "theta": 1e-9}, checkpoint_every_sweeps=1,
                      checkpoint_every_seconds=None)
    assert store.read_attrs(out)["resumed_after_sweep"] == 0
    assert store.read_attrs(out)["theta"] == 1e-9


def test_checkpoint_slots_survive_a_torn_write(tmp_path):
    """A save killed half way leaves the pointer on the previous slot; damage is discarded."""
    ck = Checkpoint(tmp_path / "out.zarr", fingerprint(a=1))
    ck.save(1, {"x": np.arange(5.0)})
    ck.save(2, {"x": np.arange(5.0) + 1})
    slot = (ck.dir / "latest").read_text()
    other = "a" if slot == "b" else "b"
    # a torn write of the next save: the other slot half written, the pointer untouched
    for f in (ck.dir / other).rglob("*"):
        if f.is_file() and "c" in f.parts:
            f.write_bytes(b"\x00garbage")
    arrays, progress = Checkpoint(tmp_path / "out.zarr", fingerprint(a=1)).load()
    assert_array_equal(arrays["x"], np.arange(5.0) + 1)
    assert progress["step"] == 2
    # the current slot damaged: the checkpoint is dropped, not trusted
    for f in (ck.dir / slot).rglob("*"):
        if f.is_file() and "c" in f.parts:
            b = bytearray(f.read_bytes())
            b[-1] ^= 0xFF
            f.write_bytes(bytes(b))
    assert Checkpoint(tmp_path / "out.zarr", fingerprint(a=1)).load() is None
    assert not ck.dir.exists()
    # another fingerprint: dropped
    ck.save(3, {"x": np.zeros(2)})
    assert Checkpoint(tmp_path / "out.zarr", fingerprint(a=2)).load() is None


@pytest.fixture(scope="module")
def distortion_store(tmp_path_factory):
    """A clustering big enough for Lloyd to take a couple of seconds."""
    rng = np.random.default_rng(3)
    blocking = Blocking((1200, 60), (1, 60))
    table = rng.random((blocking.n_vectors, blocking.n_elements, 4)) ** 3
    path = tmp_path_factory.mktemp("vq") / "distortion.zarr"
    store.write_store(path, {"distortion": table}, store.provenance(
        kind="distortion", task="synthetic", n=0, measure="random", blocking=blocking.to_dict(),
        n_actions=4))
    return path


GRID = [16, 48, 96]


def _cluster_call(dist, out):
    return (f"from vqmdp.experiments.puddle_vq import cluster\n"
            f"cluster({str(dist)!r}, {str(out)!r}, {GRID}, 10000, 1e-9)")


@pytest.mark.parametrize("kills", [ONE_KILL, RANDOM_KILLS])
def test_lloyd_resumes_bitwise_after_sigkill(kills, distortion_store, tmp_path):
    ref = tmp_path / "ref.zarr"
    t0 = time.perf_counter()
    puddle_vq.cluster(distortion_store, ref, GRID, 10000, 1e-9)
    took = time.perf_counter() - t0
    reference = store.read_store(ref)[0]
    delays, must_resume = _delays(kills, 3, 0.5 * took, 11, must_resume=1)
    resumed = 0
    for k, delay in enumerate(delays):
        out = tmp_path / f"vq{k}.zarr"
        proc = _spawn(_cluster_call(distortion_store, out))
        killed = _kill_after_checkpoint(proc, tmp_path / f".vq{k}.zarr.checkpoint", delay)
        had_checkpoint = (tmp_path / f".vq{k}.zarr.checkpoint" / "latest").exists()
        puddle_vq.cluster(distortion_store, out, GRID, 10000, 1e-9)
        arrays = store.read_store(out)[0]
        assert sorted(arrays) == sorted(reference)
        for name in reference:
            assert_array_equal(arrays[name], reference[name], err_msg=name)
        resumed += killed and had_checkpoint
    assert resumed >= must_resume, "too few kills landed during clustering"


def test_distortion_table_resumes_block_by_block(tmp_path, monkeypatch):
    """A job killed after some blocks keeps them; a torn block is computed again; the
    finished store equals one computed in one go, and a changed input starts afresh."""
    from vqmdp.vq import distortion as vqd

    exp.transitions(20, tmp_path / "mdp.zarr", eta=1e-7, renormalise=True,
                    reward_points_per_axis=2)
    exp.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", theta=1e-8, max_sweeps=1000,
                      order="ascending")
    args = (tmp_path / "mdp.zarr", tmp_path / "vi.zarr")
    reference = puddle_vq.distortions(*args, tmp_path / "ref.zarr", "state_value", 20, 1,
                                      vectors_per_block=3)
    calls = {"n": 0}
    real = vqd.distortion_table

    def dies_on_the_fourth_block(*a, **kw):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(*a, **kw)

    out = tmp_path / "d.zarr"
    monkeypatch.setattr(vqd, "distortion_table", dies_on_the_fourth_block)
    with pytest.raises(KeyboardInterrupt):
        puddle_vq.distortions(*args, out, "state_value", 20, 1, vectors_per_block=3)
    partial = tmp_path / ".d.zarr.partial"
    assert sorted(p.name for p in (partial / "blocks_done").iterdir()) == ["0", "1", "2"]
    (partial / "blocks_done" / "2").unlink()  # as if the kill tore block 2
    calls["n"] = -100
    counted = []
    monkeypatch.setattr(vqd, "distortion_table",
                        lambda *a, **kw: counted.append(1) or real(*a, **kw))
    result = puddle_vq.distortions(*args, out, "state_value", 20, 1, vectors_per_block=3)
    assert len(counted) == 7 - 2  # 20 vectors in blocks of 3: 7 blocks, 2 kept
    assert_array_equal(result, reference)
    assert not partial.exists() and store.read_attrs(out)["kind"] == "distortion"
    # a partial build for other inputs is not reused
    monkeypatch.setattr(vqd, "distortion_table", dies_on_the_fourth_block)
    calls["n"] = 0
    with pytest.raises(KeyboardInterrupt):
        puddle_vq.distortions(*args, tmp_path / "e.zarr", "state_value", 20, 1,
                              vectors_per_block=3)
    monkeypatch.setattr(vqd, "distortion_table", lambda *a, **kw: counted.append(1) or real(*a, **kw))
    counted.clear()
    puddle_vq.distortions(*args, tmp_path / "e.zarr", "difference_count", 20, 1,
                          vectors_per_block=3)
    assert len(counted) == 7


def test_resumable_rows_carry_on_after_a_kill(tmp_path):
    out = tmp_path / "rows.csv"
    calls = []

    def compute(key, fail_at=None):
        if key == fail_at:
            raise KeyboardInterrupt
        calls.append(key)
        return {"value": key * 10}, {f"a_{key}": np.arange(key + 1)}

    with pytest.raises(KeyboardInterrupt):
        resumable_steps(out, "fp", [1, 2, 3, 4], lambda k: compute(k, fail_at=3))
    assert calls == [1, 2]
    rows, arrays, ckpt = resumable_steps(out, "fp", [1, 2, 3, 4], compute)
    assert calls == [1, 2, 3, 4]                      # 1 and 2 were not computed again
    assert [r["value"] for r in rows] == [10, 20, 30, 40]
    assert_array_equal(arrays["a_2"], [0, 1, 2])
    ckpt.clear()
    # another fingerprint starts afresh
    resumable_steps(out, "fp", [1], compute)
    resumable_steps(out, "other", [1], compute)
    assert calls[-2:] == [1, 1]


def test_resumable_sweeps_log_each_sweep_and_resume(tmp_path, caplog):
    out = tmp_path / "vi.zarr"
    sweeps = ResumableSweeps(out, "fp", every_sweeps=2, every_seconds=None)
    assert sweeps.saved is None
    V = np.zeros(4)
    sweeps.start(V)
    with caplog.at_level("INFO", logger="vqmdp.checkpoint"):
        for n, new in enumerate(([0, 1, 2, 0], [0, 1, 3, 0], [0, 1, 3, 0]), start=1):
            V[:] = new
            sweeps.record(n, float(n == 1) * 2 + 0.5, V, lambda: {"V": V.copy(), "n": np.array(n)})
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("sweep ")]
    assert len(lines) == 3
    assert lines[0].startswith("sweep 1: delta 2.5, elapsed ") and lines[0].endswith(
        ", 2 states changed")
    assert lines[1].endswith(", 1 states changed") and lines[2].endswith(", 0 states changed")
    # checkpoints at sweeps 1 and 3 (the first is due at once, then every 2 sweeps)
    assert sweeps.checkpoint.saves == 2
    again = ResumableSweeps(out, "fp")
    assert_array_equal(again.saved["V"], [0, 1, 3, 0])
    assert int(again.saved["n"]) == 3
    assert ResumableSweeps(out, "other").saved is None   # another fingerprint: afresh
    sweeps.finish()
    assert not sweeps.checkpoint.dir.exists()
