"""Black box: the workflow on config/test.yaml, its whole process group killed by SIGKILL (as a
power cut or the out-of-memory killer does), then the README's recipe followed literally (the
same ``vqmdp run`` command again) finishes the run, and every result table (CSV, and the JSON
summaries beside them) is byte for byte that of an uninterrupted run.

The fast version kills a run of Fig. 2.13's table (both maps' chains, 10 jobs) while a map is
evaluated, at a random moment of that job (with -m slow: five runs of the smallest targets,
that table and a VQ store, each while a job of a chosen stage runs: value iteration,
clustering, evaluation of a map or of a VQ map); the slow one kills runs of the whole test
config at random wall-clock moments."""
from __future__ import annotations

import importlib.util
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from vqmdp import rerun

ROOT = Path(__file__).resolve().parent.parent
SMALL_TARGETS = ["results/puddle/fig2_13.csv",
                 "results/puddle/vq/n~10/wx~10/wy~1/distortion~state_value/evaluation.csv"]
# the fast version's: without the VQ store (its 3 jobs are a quarter of each run's CPU; the
# cluster test compares that store's tables between two runs)
FAST_TARGETS = SMALL_TARGETS[:1]
# stage of each fast seed: its rule and how many of its jobs the small targets hold
STAGES = [("puddle_value_iteration", 2), ("puddle_cluster", 1), ("puddle_evaluate_vq", 1),
          ("puddle_evaluate", 2), ("puddle_value_iteration", 2)]
JOB_START = re.compile(r"^(?:local)?rule (\w+):", re.M)
RUN_TIMEOUT_S = 600
needs_snakemake = pytest.mark.skipif(importlib.util.find_spec("snakemake") is None,
                                     reason="snakemake is not installed")


def recipe(targets):
    """The README's command (run from the workflow's directory); the same after a kill."""
    return [sys.executable, "-m", "vqmdp.cli", "run", "--cores", "2", "-s",
            str(ROOT / "Snakefile"), *targets, "--configfile", str(ROOT / "config" / "test.yaml")]


def finish(directory, targets, command=None, env=None) -> str:
    done = subprocess.run(command or recipe(targets), cwd=directory, capture_output=True,
                          text=True, timeout=RUN_TIMEOUT_S, env=env)
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]
    return done.stdout + done.stderr


def result_tables(directory) -> dict[str, bytes]:
    """Every result table under results/: not the logs, not the benchmarks' timings, and not
    the stores' metadata (``zarr.json`` records when and how fast the store was made). Tables
    of times (``*times.csv``) are there by name only: their content is the run's own."""
    results = Path(directory) / "results"
    return {str(p.relative_to(results)): b"" if p.name.endswith("times.csv") else p.read_bytes()
            for p in sorted(results.rglob("*"))
            if p.suffix in (".csv", ".json") and p.relative_to(results).parts[0]
            not in ("logs", "benchmarks") and not any(d.endswith(".zarr") for d in p.parts)}


def wait_until_gone(pgid, timeout_s=30.0):
    """Until no live (non-zombie) process is left in the killed process group."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        alive = []
        for p in psutil.process_iter(["pid", "status"]):
            try:
                if os.getpgid(p.pid) == pgid and p.info["status"] != psutil.STATUS_ZOMBIE:
                    alive.append(p.pid)
            except (ProcessLookupError, psutil.Error):
                pass
        if not alive:
            return
        time.sleep(0.05)
    raise AssertionError(f"processes {alive} of group {pgid} outlived SIGKILL")


def killed_run(directory, targets, when, command=None, env=None) -> str:
    """Start the recipe (or ``command``) in its own process group and SIGKILL the whole group
    at the moment ``when(output_so_far, seconds_since_start)`` first returns a delay (seconds
    from then; None throughout: the run is to kill itself); returns the output up to the
    kill."""
    proc = subprocess.Popen(command or recipe(targets), cwd=directory, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            env=env)
    t0, out, stop, timers = time.monotonic(), [], threading.Event(), []

    def kill():
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def watch():
        # a clock of its own: the moment may come while Snakemake prints nothing
        while not stop.wait(0.05):
            delay = when("".join(out), time.monotonic() - t0)
            if delay is not None:
                timers.append(threading.Timer(delay, kill))
                timers[0].start()
                return

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    try:
        for line in proc.stdout:
            out.append(line)
        proc.wait(timeout=RUN_TIMEOUT_S)
    finally:
        stop.set()
        for timer in timers:
            timer.cancel()
        if proc.poll() is None:
            kill()
    text = "".join(out)
    assert proc.returncode == -signal.SIGKILL, f"the run ended before the kill:\n{text[-3000:]}"
    wait_until_gone(proc.pid)
    return text


def at_job(rule, occurrence, delay_s):
    """Kill ``delay_s`` after the ``occurrence``-th job of ``rule`` starts."""
    def when(out, _elapsed):
        return delay_s if len([r for r in JOB_START.findall(out) if r == rule]) >= occurrence \
            else None
    return when


def at_second(moment_s):
    """Kill ``moment_s`` into the run, or at its first job if that is later (Snakemake locks
    the directory just before it starts jobs: a kill before has nothing to resume)."""
    def when(out, elapsed):
        return 0.0 if elapsed >= moment_s and JOB_START.search(out) else None
    return when


def check_resume(directory, targets, when, reference):
    text = killed_run(directory, targets, when)
    # the scenario of the issue: Snakemake's lock is left behind by the kill
    assert rerun.lock_files(directory), "SIGKILL left no lock: nothing was tested"
    finish(directory, targets)
    got = result_tables(directory)
    assert sorted(got) == sorted(reference)
    differ = [name for name in reference if got[name] != reference[name]]
    assert not differ, f"differ from the uninterrupted run: {differ}\n{text[-2000:]}"
    return text


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """The tables of an uninterrupted run of each target list, made when first asked for."""
    made = {}

    def reference(targets):
        key = tuple(targets)
        if key not in made:
            directory = tmp_path_factory.mktemp("reference")
            finish(directory, targets)
            made[key] = result_tables(directory)
            # a CSV a target; both maps' grid.json and evaluation.json
            assert "puddle/fig2_13.csv" in made[key] and len(made[key]) == len(targets) + 4
        return made[key]
    return reference


# by default one kill, during a map's evaluation (the longest job of the default run's chain),
# in the run of the fast targets; every stage, in runs of the small targets, with -m slow
FAST_STAGE_SEEDS = (3,)


@needs_snakemake
@pytest.mark.parametrize("seed", [s if s in FAST_STAGE_SEEDS else
                                  pytest.param(s, marks=pytest.mark.slow)
                                  for s in range(len(STAGES))])
def test_recipe_resumes_after_sigkill_during_a_stage(seed, references, tmp_path):
    rule, jobs = STAGES[seed]
    targets = FAST_TARGETS if seed in FAST_STAGE_SEEDS else SMALL_TARGETS
    reference = references(targets)
    rng = random.Random(seed)
    occurrence, delay_s = rng.randint(1, jobs), rng.uniform(0.0, 1.0)
    text = check_resume(tmp_path, targets, at_job(rule, occurrence, delay_s), reference)
    assert JOB_START.findall(text).count(rule) >= occurrence


def test_no_wall_clock_column_in_the_result_tables(references):
    """A rerun writes the same tables only if none holds a time of the run itself."""
    from io import StringIO

    import pandas as pd

    for name, data in references(FAST_TARGETS).items():
        if name.endswith(".csv"):
            columns = pd.read_csv(StringIO(data.decode())).columns
            assert not [c for c in columns if re.search(r"_s$|seconds|elapsed", c)], name


@pytest.fixture(scope="module")
def full_references(tmp_path_factory):
    """(tables, seconds) of an uninterrupted run of each target, made when first asked for."""
    made = {}

    def reference(target):
        if target not in made:
            directory = tmp_path_factory.mktemp(f"reference_{target}")
            t0 = time.monotonic()
            finish(directory, [target])
            made[target] = result_tables(directory), time.monotonic() - t0
        return made[target]
    return reference


@pytest.mark.slow
@needs_snakemake
@pytest.mark.parametrize("target,seed", [("all", s) for s in range(10, 18)]
                         + [("ball", s) for s in range(20, 23)])
def test_recipe_resumes_after_sigkill_at_random_moments(target, seed, full_references,
                                                        tmp_path):
    """The whole test config (``all``; ``ball``, not in it) killed at random moments."""
    tables, seconds = full_references(target)
    moment_s = random.Random(seed).uniform(2.0, 0.9 * seconds)
    check_resume(tmp_path, [target], at_second(moment_s), tables)
