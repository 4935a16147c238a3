import pandas as pd

from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup
from vqmdp.plots import baselines as baseline_plots

setup(snakemake)
inp = snakemake.input
vq = pd.read_csv(inp.vq)
dlvq = pd.read_csv(inp.dlvq)
points = puddle_baselines.comparison_points(
    pd.read_csv(inp.plain), vq[vq["kind"] == "vq"],
    dlvq[dlvq["kind"] == "vq_after_vi"], pd.read_csv(inp.value_functions),
    pd.read_csv(inp.trees), pd.concat([pd.read_csv(p) for p in [*inp.peers, *inp.kdtree, *inp.searched]], ignore_index=True))
points.to_csv(snakemake.output.csv, index=False, float_format="%.6g")
smallest = puddle_baselines.smallest_per_target(points, snakemake.params.targets)
smallest.to_csv(snakemake.output.smallest, index=False, float_format="%.6g")
baseline_plots.peers(points, snakemake.output.png)
