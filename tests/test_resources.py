"""Every rule of the workflow declares threads, mem_mb and runtime, and none declares less than
its jobs were measured to need (workflow/measured_peaks.tsv), so that a cluster's scheduler
neither kills a job nor queues it for more than it uses (README "Running on a cluster")."""
from __future__ import annotations

import re
import shutil
import sys
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from collect_peaks import parse_jobs, planned_jobs, read_peaks  # noqa: E402

RULE_FILES = sorted((ROOT / "workflow" / "rules").rglob("*.smk"))
needs_snakemake = pytest.mark.skipif(shutil.which("snakemake") is None,
                                     reason="snakemake is not installed")


def _job_rules(text):
    """{rule name: {directive: text}} of the rules in one .smk file that run something
    (script, shell or run); target-only rules (input alone) start no job."""
    out = {}
    for m in re.finditer(r"^([ \t]*)rule (\w+):\n((?:\1[ \t]+.*\n|[ \t]*\n)*)", text, re.M):
        indent, name, body = len(m.group(1)), m.group(2), m.group(3)
        sections, current = {}, None
        for line in body.splitlines():
            head = re.match(r"^\s+(\w+):\s*(.*)$", line)
            if head and len(line) - len(line.lstrip()) == indent + 4:
                current = head.group(1)
                sections[current] = head.group(2)
            elif current and line.strip():
                sections[current] += " " + line.strip()
        if {"script", "shell", "run"} & set(sections):
            out[name] = sections
    return out


def test_parser_reads_resources():
    smk = ("if X:\n\n    rule r1:\n        input:\n            a=1,\n        threads: 2\n"
           "        resources:\n            mem_mb=JOB_MB,\n            runtime=lambda wc: 3,\n"
           "        script:\n            \"../s.py\"\n\n    rule target:\n        input:\n"
           "            [1],\n")
    rules = _job_rules(smk)
    assert list(rules) == ["r1"]
    assert rules["r1"]["threads"] == "2"
    assert "mem_mb=JOB_MB," in rules["r1"]["resources"] and "runtime=" in rules["r1"]["resources"]


def test_every_rule_declares_threads_memory_and_runtime():
    """Every job rule of every task (also those added later: the test reads every .smk)."""
    missing, n_rules = [], 0
    for smk in RULE_FILES:
        for rule, spec in _job_rules(smk.read_text()).items():
            n_rules += 1
            where = f"{smk.relative_to(ROOT)}:{rule}"
            if "threads" not in spec:
                missing.append(f"{where}: no threads")
            resources = spec.get("resources", "")
            for key in ("mem_mb", "runtime"):
                if not re.search(rf"\b{key}\s*=", resources):
                    missing.append(f"{where}: no resources {key}")
    assert n_rules >= 80
    assert not missing, "\n".join(missing)


def test_dry_run_output_is_parsed():
    out = ("Building DAG of jobs...\n\nrule puddle_evaluate:\n    input: a, b\n"
           "    output: results/puddle/n~10/evaluation.json\n    jobid: 3\n"
           "    benchmark: results/benchmarks/puddle/n~10/evaluate.tsv\n"
           "    wildcards: n=10, wx=10\n    threads: 2\n"
           "    resources: tmpdir=<TBD>, mem_mb=2001, mem_mib=1909, runtime=30\n\n"
           "[Thu Dec 17 12:47:20 2026] Group job ball_pnn (jobs in lexicogr. order):\n\n"
           "    [Thu Dec 17 12:47:20 2026]\n    rule ball_compress:\n"
           "        output: results/ball/vq/blocking~w3-1-3-1-15/maps.csv, x.npz\n"
           "        wildcards: blocking=w3-1-3-1-15\n"
           "        resources: tmpdir=/tmp, runtime=30, mem_mb=2000, mem=2 GB, mem_mib=1908\n"
           "localrule all:\n    input: x\n    jobid: 0\n    resources: tmpdir=/tmp\n")
    jobs = parse_jobs(out)
    assert [j["rule"] for j in jobs] == ["puddle_evaluate", "ball_compress", "all"]
    assert jobs[1]["wildcards"] == {"blocking": "w3-1-3-1-15"}
    assert jobs[1]["resources"]["mem_mib"] == "1908"
    assert jobs[0]["wildcards"] == {"n": "10", "wx": "10"}
    assert jobs[0]["resources"]["mem_mib"] == "1909" and jobs[0]["resources"]["runtime"] == "30"
    assert jobs[0]["output"] == "results/puddle/n~10/evaluation.json"


PEAKS = read_peaks()
CONFIGS = sorted({row["config"] for row in PEAKS})


def test_measured_peaks_cover_the_tasks():
    """The file holds real runs' figures: the thesis-size jobs of every task and a whole
    test-config run."""
    rules = {row["rule"] for row in PEAKS}
    for rule in ("scoring_tables", "scoring_value_iteration_8d", "scoring_vq8", "ball_compress",
                 "goalkeeper_compress", "acrobot_value_iteration", "puddle_value_iteration",
                 "puddle_evaluate_vq"):
        assert rule in rules, rule
    assert {"config.yaml", "config/test.yaml", "config/full.yaml"} <= set(CONFIGS)
    for row in PEAKS:
        assert float(row["s"]) > 0 and float(row["max_rss_mib"]) > 0, row
        assert row["source"], row


@needs_snakemake
@pytest.mark.parametrize("configfile", CONFIGS)
def test_declared_resources_cover_the_measured_peaks(configfile):
    """For each measured job: the job the dry run of its config plans (same rule and
    wildcards; every job of the rule where none are given) asks for at least the measured
    resident memory (mem_mib >= max_rss, both MiB) and at least the measured wall time."""
    rows = [r for r in PEAKS if r["config"] == configfile]
    targets = sorted({r["target"] for r in rows})
    jobs = defaultdict(list)
    for job in planned_jobs(configfile, targets):
        jobs[job["rule"]].append(job)
    short = []
    for row in rows:
        want = dict(kv.split("=", 1) for kv in row["wildcards"].split(",") if kv)
        matching = [j for j in jobs[row["rule"]]
                    if all(j["wildcards"].get(k) == v for k, v in want.items())]
        assert matching, f"{configfile}: no planned job of {row['rule']} {row['wildcards']}"
        for job in matching:
            res = job["resources"]
            mem_mib, minutes = float(res["mem_mib"]), float(res["runtime"])
            if mem_mib < float(row["max_rss_mib"]):
                short.append(f"{row['rule']} {job['wildcards']}: mem_mib {mem_mib} < measured "
                             f"{row['max_rss_mib']} MiB ({row['source']})")
            if minutes * 60 < float(row["s"]):
                short.append(f"{row['rule']} {job['wildcards']}: runtime {minutes} min < measured "
                             f"{row['s']} s ({row['source']})")
    assert not short, "\n".join(short)
