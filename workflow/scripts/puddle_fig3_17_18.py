import pandas as pd

from vqmdp.experiments import puddle_baselines, puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import baselines as baseline_plots

setup(snakemake)
plain = puddle_vq.uncompressed_table(snakemake.input.plain)
trees = puddle_baselines.collect(snakemake.input.trees, snakemake.output.fig3_17)
vq = pd.read_csv(snakemake.input.vq)
dlvq = pd.read_csv(snakemake.input.dlvq)
baseline_plots.trees_vs_maps(trees, plain, snakemake.output.fig3_17_png)
baseline_plots.trees_vs_vq(trees, plain, vq[vq["kind"] == "vq"], snakemake.output.fig3_18)
baseline_plots.trees_vs_dlvq(trees, plain, dlvq[dlvq["kind"] == "vq_after_vi"],
                             snakemake.output.fig4_16)
