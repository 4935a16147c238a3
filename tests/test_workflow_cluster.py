"""The workflow on a cluster, without one: config/test.yaml's puddle chain run through the
cluster-generic executor with workflow/profiles/cluster-generic as shipped (its submit script
starts each job as a background process of its own session, its status script reads the job's
exit status), one group job included, against a local run of the same targets; a job killed
under the executor is reported failed and the next invocation reruns it.

The targets are a subset of the test config, small enough for CI (each cluster job starts a
Snakemake of its own, seconds of parsing): two VQ stores of the N = 10^2 map, 10 jobs (kernels,
discretise, transitions, value iteration; per store distortion, PNN + Lloyd, evaluation of
10^4 starts), whose evaluations are leaves of one group (`puddle_evaluate_vq`) that the
profile's --group-components joins into one submission.
"""
from __future__ import annotations

import filecmp
import json
from collections import Counter
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vqmdp.jobs import AUDIT_ENV

ROOT = Path(__file__).resolve().parent.parent
PROFILE = ROOT / "workflow" / "profiles" / "cluster-generic"
STORE = "results/puddle/vq/n~10/wx~10/wy~1"
KILLED = "results/puddle/n~10/vi.zarr"       # the value iteration's output
TARGETS = [f"{STORE}/distortion~state_value/evaluation.csv",
           f"{STORE}/distortion~difference_count/evaluation.csv"]
# what may differ between runs: logs and benchmarks (times, paths), the kernels' marker (the
# seconds they took to compile or load) and, in each store's root zarr.json, the attributes
# that hold a time: when it was made (`created`, vqmdp.store.provenance) and how long the
# value iteration took (`seconds`); results/README.md: no table holds a wall-clock time
VOLATILE = ("results/logs", "results/benchmarks", "results/.kernels.txt")
TIME_ATTRIBUTES = ("created", "seconds")


def _have_plugin():
    try:
        import snakemake_executor_plugin_cluster_generic  # noqa: F401
    except ImportError:
        return False
    return True


pytestmark = [
    pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed"),
    pytest.mark.skipif(not _have_plugin(),
                       reason="snakemake-executor-plugin-cluster-generic is not installed "
                              "(pip install -e '.[test]')"),
]


def _snakemake(directory, *extra):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
           "--directory", str(directory), *extra, *TARGETS,
           "--configfile", str(ROOT / "config" / "test.yaml")]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT),
                                 # every job records what it touched under results/ (vqmdp.jobs)
                                 AUDIT_ENV: str(Path(directory) / "audit.txt")},
                            start_new_session=True)


def _cluster(directory):
    # a status check a second: the shipped profile is for real queues (Snakemake's default,
    # one every 10 s)
    return _snakemake(directory, "--profile", str(PROFILE),
                      "--seconds-between-status-checks", "1")


def _outputs(directory):
    """Every file the runs made under results/, but logs and benchmarks."""
    base = Path(directory)
    return sorted(str(p.relative_to(base)) for p in (base / "results").rglob("*")
                  if p.is_file() and not str(p.relative_to(base)).startswith(VOLATILE))


def _submissions(directory):
    """The requests the shipped submit script recorded, in submission order."""
    state = Path(directory) / ".snakemake" / "cluster-local"
    out = []
    for path in sorted(state.glob("*.json"), key=lambda p: int(p.stem.split("-")[0])):
        out.append({**json.loads(path.read_text()), "id": path.stem, "state": state})
    return out


def _kill_when_submitted(proc, directory, rule, timeout=240):
    """SIGKILL the process group of ``rule``'s job as soon as it is submitted (the job is then
    in its Snakemake's start-up, seconds before it can end); the job's id."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        for job in _submissions(directory):
            pid_file = job["state"] / f"{job['id']}.pid"
            if job["name"] == rule and pid_file.exists():
                os.killpg(int(pid_file.read_text()), signal.SIGKILL)
                return job["id"]
        time.sleep(0.05)
    raise AssertionError(f"{rule} was never submitted")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    local = tmp_path_factory.mktemp("local")
    cluster = tmp_path_factory.mktemp("cluster")
    # the local run beside the cluster's first invocation (both chains are mostly one job at a
    # time, so together they fit CI's two cores better than one after the other)
    proc = _snakemake(local, "--cores", "2")
    # first invocation: the value iteration's job is killed under the executor
    first = _cluster(cluster)
    killed = _kill_when_submitted(first, cluster, "puddle_value_iteration")
    first_log, _ = first.communicate(timeout=300)
    first_made = (cluster / KILLED).exists()
    local_log, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, local_log[-4000:]
    # second invocation: the same command
    second = _cluster(cluster)
    second_log, _ = second.communicate(timeout=300)
    return {"local": local, "cluster": cluster, "local_log": local_log,
            "first": first, "first_log": first_log, "killed": killed,
            "first_made": first_made, "second": second, "second_log": second_log}


def test_killed_job_is_reported_failed(runs):
    status = PROFILE / "status"
    out = subprocess.run([str(status), runs["killed"]], cwd=runs["cluster"], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "failed"          # gone without an exit status
    assert runs["first"].returncode != 0, runs["first_log"][-3000:]
    assert "Error in rule puddle_value_iteration" in runs["first_log"], runs["first_log"][-3000:]
    assert not runs["first_made"]           # the job's output was not made


def test_next_invocation_reruns_it_and_finishes(runs):
    log = runs["second_log"]
    assert runs["second"].returncode == 0, log[-4000:]
    assert "rule puddle_value_iteration:" in log            # rerun, not taken as done
    names = [job["name"] for job in _submissions(runs["cluster"])]
    assert names.count("puddle_value_iteration") == 2
    # every job of the second invocation ran through the submit script and ended well
    for job in _submissions(runs["cluster"]):
        if job["id"] != runs["killed"]:
            assert (job["state"] / f"{job['id']}.exit").read_text().strip() == "0", job


def test_group_job_is_one_submission(runs):
    """The two stores' evaluations (group puddle_evaluate_vq) went as one submission of two
    jobs, with the group's summed request; the rules' own requests reach the submit script."""
    jobs = _submissions(runs["cluster"])
    groups = [j for j in jobs if j["type"] == "group"]
    assert [g["name"] for g in groups] == ["puddle_evaluate_vq"], jobs
    assert "Submitted group job" in runs["second_log"]
    assert "puddle_evaluate_vq" not in [j["name"] for j in jobs if j["type"] == "single"]
    single = {j["name"]: j for j in jobs if j["type"] == "single"}
    assert single["puddle_value_iteration"]["threads"] == 2
    assert single["puddle_value_iteration"]["mem_mb"] >= 2000
    assert single["puddle_value_iteration"]["runtime"] >= 30
    assert groups[0]["mem_mb"] >= 2 * 2000        # two jobs side by side


def test_outputs_equal_a_local_run(runs):
    local, cluster = runs["local"], runs["cluster"]
    names = _outputs(local)
    assert names == _outputs(cluster)
    assert len(names) >= 20 and all(any(n.startswith(t) for n in names) for t in TARGETS)
    same, mismatch, errors = filecmp.cmpfiles(local, cluster, names, shallow=False)
    assert not errors, errors
    assert len(same) >= 0.9 * len(names)        # chunks, tables, JSON, figures: byte for byte
    for name in mismatch:
        # only a store's root attributes may differ, and only in the times they record
        assert name.endswith(".zarr/zarr.json"), name
        a, b = (json.loads((d / name).read_text()) for d in (local, cluster))
        for meta in (a, b):
            for key in TIME_ATTRIBUTES:
                meta["attributes"].pop(key, None)
        assert a == b, name


def test_no_job_touches_a_path_it_did_not_declare(runs):
    """The audit of every job's paths under results/ (vqmdp.jobs.audit_paths): scripts and the
    library code they call open only their rules' inputs, outputs and logs, as a node of a
    cluster without a shared file system would require. Each job that ran reports itself."""
    for run, n_jobs in (("local", 10), ("cluster", 10)):
        lines = (runs[run] / "audit.txt").read_text().splitlines()
        audited = [line for line in lines if line.startswith("audited ")]
        assert len(audited) == n_jobs, lines
        assert all(int(line.split()[2]) > 0 for line in audited), lines
        assert not [line for line in lines if line.startswith("undeclared ")], lines


def test_next_invocation_redoes_only_what_the_kill_left_undone(runs):
    """The jobs that had ended before the kill (kernels, discretisation, transitions: the value
    iteration's inputs) are submitted once in all and not run again by the second invocation;
    the killed value iteration twice; every later job once, the group's two in one submission."""
    names = Counter(job["name"] for job in _submissions(runs["cluster"]))
    done_before = ("compile_kernels", "puddle_discretise", "puddle_transitions")
    assert names == {**{rule: 1 for rule in done_before}, "puddle_value_iteration": 2,
                     "puddle_distortion": 2, "puddle_cluster": 2, "puddle_evaluate_vq": 1}, names
    for rule in done_before:
        assert f"rule {rule}:" not in runs["second_log"], rule
        assert f"rule {rule}:" in runs["first_log"], rule
