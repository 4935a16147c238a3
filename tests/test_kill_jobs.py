"""Black box: the long jobs that are not value iterations of a map (a VQ map's value iteration,
a task's evaluation of every map, the localisation's Table 6.9) killed by SIGKILL in their own
process right after a checkpoint was saved, with the next step half done, then run again:
the rerun says it resumes, computes only what is missing, and writes what an uninterrupted
run writes, byte for byte.

The kill comes from inside (``Checkpoint.save`` patched in the killed process only), so it
lands at a known step however loaded the machine; by default one kill per job, more steps
with -m slow. The workflow-level recipe after a kill (locks, ``vqmdp run``) is
tests/test_kill_resume.py's.
"""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from vqmdp import store

ROOT = Path(__file__).resolve().parent.parent

KILL_AFTER_SAVE = textwrap.dedent("""
    import os, signal
    from vqmdp import checkpoint
    _save = checkpoint.Checkpoint.save

    def save(self, *args, **kwargs):
        _save(self, *args, **kwargs)
        if self.saves == {n}:
            os.kill(os.getpid(), signal.SIGKILL)

    checkpoint.Checkpoint.save = save
""")


def run_job(code: str, kill_after_save: int | None = None) -> str:
    """Run ``code`` in a fresh Python process (logging to stderr); killed by SIGKILL right
    after its ``kill_after_save``-th checkpoint save, if given. Returns the log."""
    prelude = "import logging\nlogging.basicConfig(level=logging.INFO)\n"
    if kill_after_save is not None:
        prelude += KILL_AFTER_SAVE.format(n=kill_after_save)
    done = subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=600)
    if kill_after_save is None:
        assert done.returncode == 0, done.stderr[-3000:]
    else:
        assert done.returncode == -signal.SIGKILL, \
            f"the job ended before its checkpoint save {kill_after_save}:\n{done.stderr[-3000:]}"
    return done.stderr


def run_here(code: str) -> None:
    """The same job in this process: the uninterrupted reference."""
    exec(textwrap.dedent(code), {})


def kill_and_resume(code: str, output: Path, kill_after_save: int) -> str:
    run_job(code, kill_after_save)
    checkpoint = output.with_name(f".{output.name}.checkpoint")
    assert checkpoint.is_dir(), "the kill left no checkpoint: nothing was tested"
    log = run_job(code)
    assert "resuming" in log, log[-3000:]
    assert not checkpoint.exists(), "the finished job left its checkpoint"
    return log


def fast_and_slow(fast, slow):
    return [fast] + [pytest.param(n, marks=pytest.mark.slow) for n in slow]


# ----------------------------------------------------------------------------- VQ value iteration
@pytest.fixture(scope="module")
def vq20(stores20, tmp_path_factory):
    from vqmdp.experiments import puddle_vq

    d = tmp_path_factory.mktemp("vqvi_kill")
    puddle_vq.cluster(stores20["dist"], d / "vq.zarr", [1, 2], 20)
    return d


def _vqvi_code(stores20, vq, out):
    return f"""
        from vqmdp.experiments import puddle_vqvi
        puddle_vqvi.vq_value_iterate({str(stores20['mdp'])!r}, {str(stores20['vi'])!r},
                                     {str(vq)!r}, {str(out)!r}, max_sweeps=10, theta=1e-6,
                                     code="test", checkpoint_every_seconds=0)
    """


def _vqvi_output(path):
    arrays, attrs = store.read_store(path)
    return {k: v.tobytes() for k, v in arrays.items()}, json.dumps(attrs["summary"])


@pytest.fixture(scope="module")
def vqvi_reference(stores20, vq20):
    out = vq20 / "reference" / "vqvi.zarr"
    out.parent.mkdir()
    run_here(_vqvi_code(stores20, vq20 / "vq.zarr", out))
    return _vqvi_output(out)


@pytest.mark.parametrize("kill_after_save", fast_and_slow(7, [1, 15, 25, 38]))
def test_vq_value_iteration_resumes_after_sigkill_within_a_sweep_run(
        stores20, vq20, vqvi_reference, tmp_path, kill_after_save):
    """A save after every sweep (N_c = 1, 2, each method, 10 sweeps at most): the kill falls
    in the sweeps of one (N_c, method), the
    rerun goes on from that sweep (Fig. 4.4's codebooks met so far and Fig. 4.5's V kept)."""
    out = tmp_path / "vqvi.zarr"
    log = kill_and_resume(_vqvi_code(stores20, vq20 / "vq.zarr", out), out, kill_after_save)
    assert "after sweep" in log
    assert _vqvi_output(out) == vqvi_reference


# ----------------------------------------------------------------------------- a task's evaluation
@pytest.fixture(scope="module")
def brake_stores(tmp_path_factory):
    """The worked example's task (examples/user_task/brake.py), small: transitions, value
    iteration and the VQ maps of two blockings, as the workflow's jobs write them."""
    from vqmdp.experiments import task_vq

    d = tmp_path_factory.mktemp("task_kill")
    spec = {"name": "brake", "module": str(ROOT / "examples" / "user_task" / "brake.py"),
            "params": {"n_x": 12, "n_v": 12, "samples_per_axis": 2}}
    task_vq.transitions(spec, d / "mdp.zarr", "brake")
    task_vq.value_iterate(d / "mdp.zarr", d / "vi.zarr", 1e-6, 100000)
    vq = []
    for widths in ([1, 0], [2, 4]):
        path = d / f"vq_{task_vq.blocking_name(widths)}.zarr"
        task_vq.compress(d / "mdp.zarr", d / "vi.zarr", path, widths, [1, 2, 4],
                         lloyd_max_iterations=10)
        vq.append(str(path))
    return d, vq


def _evaluate_code(d, vq, out):
    return f"""
        from vqmdp.experiments import task_vq
        task_vq.evaluate({str(d / 'mdp.zarr')!r}, {str(d / 'vi.zarr')!r}, {vq!r}, {str(out)!r},
                         episodes=200, seed=0, code="test")
    """


@pytest.mark.parametrize("kill_after_save", fast_and_slow(3, [1, 2, 6]))
def test_task_evaluation_resumes_after_sigkill_between_maps(brake_stores, tmp_path,
                                                            kill_after_save):
    """One save per map evaluated (random policy, uncompressed map, 2 x 3 VQ maps): the
    rerun evaluates only the maps after the kill and writes the same table."""
    d, vq = brake_stores
    reference = tmp_path / "reference.csv"
    run_here(_evaluate_code(d, vq, reference))
    out = tmp_path / "evaluation.csv"
    log = kill_and_resume(_evaluate_code(d, vq, out), out, kill_after_save)
    assert f"resuming with {kill_after_save} of 8 done" in log
    assert out.read_bytes() == reference.read_bytes()


# ----------------------------------------------------------------------------- Table 6.9
LOC_READINGS = [
    {"mode": "strict", "pose": "gaussian", "ball_error": "gaussian", "ball_rel": 0.3},
    {"mode": "protocol", "pose": "gaussian", "persistence": 0.9, "ball_error": "uniform",
     "ball_rel": 0.3},
    {"mode": "protocol", "pose": "mcl", "variant": "uniform", "ball_error": "gaussian",
     "ball_rel": 0.3},
]


@pytest.fixture(scope="module")
def ball_stores(tmp_path_factory):
    """The going-to-ball task's coarse tables and map, and config/test.yaml's localisation
    section with three readings (strict, protocol, the localiser's) and a VQ map by name."""
    import yaml

    from vqmdp.experiments import ball as eb
    from vqmdp.tasks.ball_blockings import grid_from

    d = tmp_path_factory.mktemp("loc_kill")
    grid = grid_from("coarse")
    eb.build_tables(grid.to_dict(), d / "tables.zarr", d / "a.csv", d / "b.csv", 1000, 500,
                    0.01, 0)
    eb.value_iterate(d / "tables.zarr", d / "vi.zarr", "zero", 3000)
    cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())["localisation"]
    cfg["protocol"].update(readings=LOC_READINGS, n_trials=[5, 10],
                           vq_map={"blocking": "w1-1-1-3-5", "n_codewords": 4})
    (d / "loc.json").write_text(json.dumps(cfg))
    return d


def _table6_9_code(d, out):
    return f"""
        import json
        from vqmdp.experiments import loc
        cfg = json.loads(open({str(d / 'loc.json')!r}).read())
        loc.table6_9(cfg, {str(d / 'tables.zarr')!r}, {str(d / 'vi.zarr')!r}, None, 3,
                     {str(out)!r}, {str(out.with_suffix('.png'))!r}, code="test")
    """


@pytest.mark.parametrize("kill_after_save", fast_and_slow(5, [1, 12, 23]))
def test_table6_9_resumes_after_sigkill_between_readings(ball_stores, tmp_path,
                                                         kill_after_save):
    """One save per (condition, map, reading): 4 x 2 x 3 = 24 steps; the rerun runs the
    readings after the kill and writes the same table."""
    reference = tmp_path / "reference.csv"
    run_here(_table6_9_code(ball_stores, reference))
    out = tmp_path / "table6_9.csv"
    log = kill_and_resume(_table6_9_code(ball_stores, out), out, kill_after_save)
    assert f"resuming with {kill_after_save} of 24 done" in log
    assert out.read_bytes() == reference.read_bytes()
    assert np.isfinite(np.genfromtxt(out, delimiter=",", names=True)["success_rate"]).all()
