"""Black box: the 8-D scoring value iteration of the workflow (coarse grid) killed by SIGKILL
at ten points, random moments and chosen ones (while a slab's chunks are written, while a
mark or the sweep history is written), then the README's command run again: the finished
values and map are bit for bit those of an uninterrupted run."""
from __future__ import annotations

import os
import random
import shutil
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_array_equal
from test_kill_resume import JOB_START, finish, killed_run, needs_snakemake

from vqmdp import rerun
from vqmdp.experiments import scoring as es

ROOT = Path(__file__).resolve().parent.parent
TARGET = "results/scoring/vi8.json"
RULE = "scoring_value_iteration_8d"

# the test config with a shorter run: sweeps until Delta <= 5 steps (about 80 on the coarse
# grid); everything else as config/test.yaml
SITE = textwrap.dedent('''
    # killed by the test at a chosen point: VQMDP_TEST_KILL=<function>:<call>
    import os, signal
    point = os.environ.get("VQMDP_TEST_KILL")
    if point:
        name, nth = point.split(":")
        try:
            from vqmdp.experiments import scoring_vi as sv
        except Exception:
            sv = None
        if sv is not None:
            real = getattr(sv, name)
            calls = {"n": 0}

            def die():
                os.killpg(os.getpgid(0), signal.SIGKILL)

            if name == "_write_slabs":
                def patched(group, target, work, sweep, slabs, values, *rest):
                    calls["n"] += 1
                    if calls["n"] == int(nth):
                        target[int(slabs[0]):int(slabs[-1]) + 1] = values  # not the map
                        die()
                    return real(group, target, work, sweep, slabs, values, *rest)
            else:  # _atomic_json: the temporary file written, not yet renamed
                def patched(path, obj):
                    if (path.name == "history.json") == (
                            os.environ.get("VQMDP_TEST_KILL_FILE") == "history"):
                        calls["n"] += 1
                    if calls["n"] == int(nth):
                        tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
                        tmp.write_text("{partial")
                        die()
                    return real(path, obj)
            setattr(sv, name, patched)
''')


def at_sweep(directory, sweep, delay_s):
    """Kill ``delay_s`` after the 8-D job's log first mentions ``sweep`` (a random moment
    inside a random sweep: loading, computing or writing slabs, marks or history)."""
    log = Path(directory) / "results" / "logs" / "scoring" / "value_iteration_8d.log"

    def when(_out, _elapsed):
        try:
            return delay_s if f"sweep {sweep}:" in log.read_text() else None
        except FileNotFoundError:
            return None
    return when


def command(config):
    return [sys.executable, "-m", "vqmdp.cli", "run", "--cores", "2", "-s",
            str(ROOT / "Snakefile"), TARGET, "--configfile", str(config)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run, and a copy of its directory with everything but the 8-D job."""
    base = tmp_path_factory.mktemp("scoring_kill")
    cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    cfg["scoring"]["vi8"]["stop_delta_steps"] = 5.0
    config = base / "config.yaml"
    config.write_text(yaml.safe_dump(cfg))
    site = base / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(SITE)
    ref = base / "reference"
    ref.mkdir()
    finish(ref, None, command(config))
    values, codes = es.read_values(ref / TARGET), es.read_map(ref / TARGET)
    # the directory before the 8-D job: tables and 5-D map made, no 8-D output yet
    start = base / "start"
    shutil.copytree(ref, start, symlinks=True)
    (start / TARGET).unlink()
    shutil.rmtree(start / "results" / "scoring" / "store")
    (start / "results" / "logs" / "scoring" / "value_iteration_8d.log").unlink()
    return config, site, start, values, codes


# seeds 0-4: chosen points; 5-9: random moments of the job
POINTS = [("_write_slabs", None), ("_write_slabs", None), ("_atomic_json", "mark"),
          ("_atomic_json", "mark"), ("_atomic_json", "history")]


# by default one kill while a slab's chunks are written (CI's time); all ten with -m slow
FAST_SEEDS = (0,)


@needs_snakemake
@pytest.mark.parametrize("seed", [s if s in FAST_SEEDS else pytest.param(s, marks=pytest.mark.slow)
                                  for s in range(10)])
def test_the_8d_value_iteration_resumes_bitwise_after_sigkill(seed, reference, tmp_path):
    config, site, start, values, codes = reference
    directory = tmp_path / "run"
    shutil.copytree(start, directory, symlinks=True)
    rng = random.Random(seed)
    env = dict(os.environ)
    if seed < len(POINTS):
        name, which = POINTS[seed]
        env.update(PYTHONPATH=os.pathsep.join([str(site), env.get("PYTHONPATH", "")]),
                   VQMDP_TEST_KILL=f"{name}:{rng.randint(2, 60)}",
                   VQMDP_TEST_KILL_FILE=which or "")
        when = lambda out, elapsed: None   # noqa: E731  (the job kills itself)
    else:
        when = at_sweep(directory, rng.randint(2, 60), rng.uniform(0.0, 0.05))
    text = killed_run(directory, None, when, command(config), env)
    assert RULE in JOB_START.findall(text), text[-2000:]
    assert rerun.lock_files(directory), "SIGKILL left no lock: nothing was tested"
    work = directory / "results" / "scoring" / "store" / "vi8.work"
    assert work.exists(), "killed before the work store was made"
    finish(directory, None, command(config))
    assert_array_equal(es.read_values(directory / TARGET), values)
    assert_array_equal(es.read_map(directory / TARGET), codes)
    assert np.count_nonzero(codes == 255) > 0
