"""Collect the measured peaks of a workflow run into workflow/measured_peaks.tsv.

    python benchmarks/collect_peaks.py RUN_DIR --configfile config/test.yaml \
        --source "2-core machine, --cores 1, load 3-8" [TARGET ...]

RUN_DIR is a workflow directory a run finished in (its results/benchmarks/). A dry run of the
same config and targets in an empty folder names the rule and wildcards of each benchmark
file; every benchmark found becomes one row (config, target, rule, wildcards, s, max_rss_mib,
source), replacing the rows of the same config, rule and wildcards. tests/test_resources.py
checks that no rule declares less than these rows (workflow/rules/common.smk, "resources").
"""
from __future__ import annotations

import argparse
import csv
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PEAKS = ROOT / "workflow" / "measured_peaks.tsv"
FIELDS = ["config", "target", "rule", "wildcards", "s", "max_rss_mib", "source"]


def planned_jobs(configfile, targets):
    """[{rule, wildcards, output, benchmark, resources}] of a dry run in an empty folder."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "snakemake", "-n", "--nolock", "--cores", "1",
               "-s", str(ROOT / "Snakefile"), "--directory", tmp, *targets,
               "--configfile", str(ROOT / configfile)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        raise RuntimeError(out[-3000:])
    return parse_jobs(out)


def parse_jobs(out):
    """The jobs a Snakemake dry run printed (group jobs' members too): rule, wildcards (dict), output (first path),
    benchmark, resources (dict of strings)."""
    jobs = []
    for block in re.split(r"\n(?=[ \t]*(?:local)?rule \w+:\n)", out):
        m = re.match(r"[ \t]*(?:local)?rule (\w+):\n", block)
        if not m:
            continue
        # a group job's members are indented four more spaces
        fields = dict(re.findall(r"^[ \t]+(\w+): (.*)$", block, re.M))
        wildcards = dict(kv.split("=", 1) for kv in fields.get("wildcards", "").split(", ") if kv)
        resources = dict(kv.split("=", 1) for kv in fields.get("resources", "").split(", ")
                         if "=" in kv)
        jobs.append({"rule": m.group(1), "wildcards": wildcards,
                     "output": fields.get("output", "").split(", ")[0],
                     "benchmark": fields.get("benchmark"), "resources": resources})
    return jobs


def format_wildcards(wildcards):
    return ",".join(f"{k}={v}" for k, v in sorted(wildcards.items()))


def read_peaks(path=PEAKS):
    with open(path, newline="") as f:
        return [row for row in csv.DictReader((line for line in f if not line.startswith("#")),
                                              delimiter="\t")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--configfile", required=True)
    ap.add_argument("--source", required=True, help="machine, cores and load of the run")
    ap.add_argument("targets", nargs="*", default=["all"])
    args = ap.parse_intermixed_args(argv)
    new = []
    for job in planned_jobs(args.configfile, args.targets):
        tsv = args.run_dir / job["benchmark"] if job["benchmark"] else None
        if tsv is None or not tsv.exists():
            continue
        with open(tsv, newline="") as f:
            rows = list(csv.DictReader(f, delimiter="\t"))
        new.append({"config": args.configfile, "target": job["output"], "rule": job["rule"],
                    "wildcards": format_wildcards(job["wildcards"]),
                    "s": f"{max(float(r['s']) for r in rows):.2f}",
                    "max_rss_mib": f"{max(float(r['max_rss']) for r in rows):.1f}",
                    "source": args.source})
    header = [line for line in PEAKS.read_text().splitlines(keepends=True)
              if line.startswith("#")] if PEAKS.exists() else []
    keys = {(r["config"], r["rule"], r["wildcards"]) for r in new}
    old = [r for r in read_peaks()
           if (r["config"], r["rule"], r["wildcards"]) not in keys] if PEAKS.exists() else []
    with open(PEAKS, "w", newline="") as f:
        f.writelines(header)
        w = csv.DictWriter(f, FIELDS, delimiter="\t", lineterminator="\n")
        w.writeheader()
        w.writerows(old + new)
    print(f"{len(new)} rows from {args.run_dir} into {PEAKS}")


if __name__ == "__main__":
    main()
