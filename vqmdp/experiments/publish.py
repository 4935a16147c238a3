"""Publishing a long run's small outputs (DESIGN.md, "Results are targets"): its tables, figures
and histories copied under ``results/published/<name>/`` with a manifest naming the commit,
the config, the fingerprints of what made them, the machine, each stage's wall time and the
run's stops and resumes, and the SHA-256 of every file. Published files are a record of a run,
never an input that replaces computing: ``verify`` checks that a folder still matches its
manifest.

    python -m vqmdp.experiments.publish NAME --results results/scoring --files table6_14.csv ...
        --dest results/published [--config A.yaml B.yaml] [--stops stops.md]
        [--vi8 results/scoring/vi8.json] [--benchmarks results/benchmarks/scoring]
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

from ..lazy import pandas as pd
import yaml

MANIFEST = "manifest.json"


def sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _commit(root: Path) -> dict:
    def git(*args):
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True)
        return out.stdout.strip() if out.returncode == 0 else None

    return {"commit": git("rev-parse", "HEAD"), "dirty": bool(git("status", "--porcelain"))}


def _machine() -> dict:
    out = {"platform": platform.platform(), "python": platform.python_version(),
           "cpus": os.cpu_count()}
    try:
        import psutil

        out["memory_gib"] = round(psutil.virtual_memory().total / 2**30, 1)
    except ImportError:
        pass
    return out


def _merged_config(paths) -> dict:
    """The configs as Snakemake merges them: later files update earlier ones, key by key."""
    def update(base, new):
        for k, v in new.items():
            base[k] = update(base.get(k, {}), v) if isinstance(v, dict) and isinstance(
                base.get(k), dict) else v
        return base

    merged = {}
    for p in paths:
        merged = update(merged, yaml.safe_load(Path(p).read_text()) or {})
    return merged


def stage_times(benchmarks: Path) -> dict:
    """Each stage's wall time [s] and peak memory [MB] from Snakemake's benchmark files."""
    out = {}
    for tsv in sorted(Path(benchmarks).glob("*.tsv")):
        df = pd.read_csv(tsv, sep="\t")
        out[tsv.stem] = {"seconds": float(df["s"].iloc[-1]),
                         "max_rss_mb": float(df["max_rss"].iloc[-1])
                         if "max_rss" in df and df["max_rss"].iloc[-1] != "-" else None}
    return out


def publish(name: str, results, files, dest_root, configs=(),
            stops=None, vi8=None, benchmarks=None, extra=None, root=".") -> dict:
    """Copy ``files`` (names under ``results``) to ``dest_root/name/`` and write the manifest;
    ``vi8``: the 8-D value iteration's manifest (its sweeps, Delta, fingerprint and history
    are recorded and the history copied); ``stops``: a text file listing the run's stops and
    resumes; ``benchmarks``: the folder of the stages' benchmark files."""
    results, dest = Path(results), Path(dest_root) / name
    dest.mkdir(parents=True, exist_ok=True)
    copied = {}
    for f in files:
        src = results / f
        if not src.is_file():
            raise FileNotFoundError(f"{src}: no such output to publish")
        shutil.copyfile(src, dest / Path(f).name)
        copied[Path(f).name] = None
    man = {"name": name, "published": datetime.now(timezone.utc).isoformat(timespec="seconds"),
           **_commit(Path(root)), "machine": _machine(),
           "config": _merged_config(configs) if configs else None,
           "config_files": [str(c) for c in configs]}
    if vi8 is not None:
        run = json.loads(Path(vi8).read_text())
        history = Path(run["store"]) / "history.json"
        shutil.copyfile(history, dest / "vi8_history.json")
        copied["vi8_history.json"] = None
        h = json.loads(history.read_text())
        man["vi8"] = {"sweeps": run["sweeps"], "delta_steps": run["delta_steps"],
                      "fingerprint": run["fingerprint"], "sweep_seconds": run["seconds"],
                      "first_sweep_below_1_step": next(
                          (e["sweep"] for e in h if e["delta_steps"] < 1), None)}
    if benchmarks is not None:
        man["stages"] = stage_times(Path(benchmarks))
    if stops is not None:
        man["stops"] = [line.strip() for line in Path(stops).read_text().splitlines()
                        if line.strip()]
    if extra:
        man.update(extra)
    man["files"] = {f: sha256(dest / f) for f in sorted(copied)}
    (dest / MANIFEST).write_text(json.dumps(man, indent=1) + "\n")
    return man


def verify(folder) -> list[str]:
    """The files of a published folder whose SHA-256 differs from its manifest's, or that are
    missing or not listed (empty: all match)."""
    folder = Path(folder)
    man = json.loads((folder / MANIFEST).read_text())
    bad = [f for f, h in man["files"].items()
           if not (folder / f).is_file() or sha256(folder / f) != h]
    listed = set(man["files"]) | {MANIFEST}
    bad += [p.name for p in folder.iterdir() if p.is_file() and p.name not in listed]
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vqmdp.experiments.publish",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("name")
    ap.add_argument("--results", required=True)
    ap.add_argument("--files", nargs="+", required=True)
    ap.add_argument("--dest", required=True,
                    help="the folder of published runs, e.g. results/published")
    ap.add_argument("--config", nargs="*", default=[])
    ap.add_argument("--stops")
    ap.add_argument("--vi8")
    ap.add_argument("--benchmarks")
    ap.add_argument("--root", default=".")
    a = ap.parse_args(argv)
    man = publish(a.name, a.results, a.files, a.dest, a.config, a.stops, a.vi8, a.benchmarks,
                  root=a.root)
    print(f"published {len(man['files'])} files to {Path(a.dest) / a.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
