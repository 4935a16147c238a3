"""Going to ball (Sec. 6.2): the times of the Snakemake jobs against the issue's targets.

Run after `snakemake --cores 2 ball`; reads the rules' benchmark files (wall time, peak RSS)
and the stores' own timings, writes results/bench/ball.csv and ball.md. Targets on 2 cores:
both factor tables <= 30 s, value iteration <= 120 s, the whole PNN grid with its
evaluations <= 1 h (the thesis: 13.6 s + 16.0 s, 25 min, 4.5-163 min per blocking).
"""
from pathlib import Path

import pandas as pd

from common import job_benchmark, machine_info, machine_markdown, markdown_table

from vqmdp import store

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "results" / "benchmarks" / "ball"
OUT = ROOT / "results" / "bench"


def main():
    tables = store.read_attrs(ROOT / "results/ball/tables.zarr")
    vi = store.read_attrs(ROOT / "results/ball/vi.zarr")
    grid = set(pd.read_csv(ROOT / "results/ball/vq_grid.csv")["blocking"])
    # one benchmark per blocking: results/benchmarks/ball/vq/blocking~{name}/compress.tsv
    compress = [p for p in sorted(BENCH.glob("vq/blocking~*/compress.tsv"))
                if p.parent.name.removeprefix("blocking~") in grid]
    per = pd.DataFrame([pd.read_csv(p, sep="\t").iloc[0] for p in compress])
    rows = [
        ("tables (both, Monte Carlo)", tables["robot_seconds"] + tables["ball_seconds"], 30.0,
         13.6 + 16.0),
        ("value iteration (all sweeps)", vi["total_seconds"], 120.0, 1.3e3),
        (f"PNN grid, {len(compress)} blockings with evaluations (sum of job times)",
         float(per["s"].sum()) if len(per) else float("nan"), 3600.0, float("nan")),
    ]
    df = pd.DataFrame(rows, columns=["step", "seconds", "target_s", "thesis_s"])
    df["meets_target"] = df["seconds"] <= df["target_s"]
    df["sweeps"] = [None, vi["sweeps"], None]
    df["peak_rss_MB"] = [job_benchmark("ball", "tables")["max_rss"], job_benchmark("ball", "value_iteration")["max_rss"],
                         per["max_rss"].max() if len(per) else None]
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / "ball.csv", index=False, float_format="%.6g")
    info = machine_info()
    lines = ["# Going to ball: times against the targets", "",
             "From the Snakemake benchmark files of one `snakemake --cores 2 ball` run; the "
             "compress jobs ran two at a time, so their sum is CPU-job time, not wall time.",
             "", "## Machine", "", machine_markdown(info), "", markdown_table(df), ""]
    if len(per):
        lines += [f"Per blocking: median {per['s'].median():.1f} s, max {per['s'].max():.1f} s.",
                  ""]
    (OUT / "ball.md").write_text("\n".join(lines))
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
