"""The cluster profiles: what they group exists in the rules, and the Slurm profile is one
Snakemake accepts (a dry run of the test config with the Slurm executor plugin installed)."""
from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
PROFILES = ROOT / "workflow" / "profiles"
RULE_FILES = sorted((ROOT / "workflow" / "rules").rglob("*.smk"))


def _groups_in_rules():
    return {g for smk in RULE_FILES for g in re.findall(r'^\s+group: "(\w+)"$', smk.read_text(), re.M)}


@pytest.mark.parametrize("name", ["slurm", "cluster-generic"])
def test_profiles_group_what_the_rules_group(name):
    profile = yaml.safe_load((PROFILES / name / "config.yaml").read_text())
    joined = {item.split("=")[0]: int(item.split("=")[1]) for item in profile["group-components"]}
    assert set(joined) == _groups_in_rules() and joined, (joined, _groups_in_rules())
    assert all(n > 1 for n in joined.values())
    assert profile["rerun-incomplete"] is True


def test_cluster_generic_commands_are_scripts_beside_it():
    profile = yaml.safe_load((PROFILES / "cluster-generic" / "config.yaml").read_text())
    for key in ("submit", "status", "cancel"):
        script = PROFILES / "cluster-generic" / profile[f"cluster-generic-{key}-cmd"]
        assert script.is_file() and script.stat().st_mode & 0o111, script


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
@pytest.mark.skipif(importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
                    reason="snakemake-executor-plugin-slurm is not installed (pip install -e '.[cluster]')")
def test_slurm_profile_validates_on_the_test_config(tmp_path):
    """snakemake --profile workflow/profiles/slurm -n: the profile's keys (its slurm-* settings
    are known only to the plugin) and the rules' resources are accepted, and the 17 PNN jobs of
    the coarse ball grid go as one group submission."""
    cmd = [sys.executable, "-m", "snakemake", "--profile", str(PROFILES / "slurm"), "-n",
           "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path),
           "results/puddle/n~10/evaluation.json", "results/ball/fig6_14.csv",
           "--configfile", str(ROOT / "config" / "test.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert "profiles/slurm for setting default command line arguments" in out
    assert out.count("Group job ball_pnn") == 1 and out.count("rule ball_compress:") == 17
    assert re.search(r"resources: .*mem_mb=\d+.*", out) and "runtime=" in out


JOBSCRIPT = """#!/bin/sh
# properties = {"type": "single", "rule": "r", "jobid": 4, "threads": 2, "resources": {"mem_mb": 2001, "runtime": 31}}
%s
"""


def test_cluster_generic_scripts_submit_report_and_cancel(tmp_path):
    """The shipped submit, status and cancel scripts on their own: a job's request is read
    from its script, its status follows its exit status, a job gone without one (cancelled,
    killed) failed."""
    here = PROFILES / "cluster-generic"

    def submit(body):
        script = tmp_path / f"job{len(list(tmp_path.glob('job*')))}.sh"
        script.write_text(JOBSCRIPT % body)
        return subprocess.run([str(here / "submit"), str(script)], cwd=tmp_path,
                              capture_output=True, text=True, check=True).stdout.strip()

    def status(job_id):
        return subprocess.run([str(here / "status"), job_id], cwd=tmp_path, capture_output=True,
                              text=True, check=True).stdout.strip()

    ok, bad, slow = submit("exit 0"), submit("exit 3"), submit("sleep 60")
    state = tmp_path / ".snakemake" / "cluster-local"
    assert json.loads((state / f"{ok}.json").read_text()) == {
        "name": "r", "type": "single", "threads": 2, "mem_mb": 2001, "runtime": 31, "jobs": 4}
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and "running" in (status(ok), status(bad)):
        time.sleep(0.1)
    assert (status(ok), status(bad)) == ("success", "failed")
    assert status(slow) == "running"
    subprocess.run([str(here / "cancel"), slow], cwd=tmp_path, check=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and status(slow) == "running":
        time.sleep(0.1)
    assert status(slow) == "failed"
    assert not (state / f"{slow}.exit").exists()      # stopped, not ended
