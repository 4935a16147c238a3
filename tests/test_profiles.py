"""The cluster profiles: what they group exists in the rules, and the Slurm profile is one
Snakemake accepts (a dry run of the test config with the Slurm executor plugin installed)."""
from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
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
