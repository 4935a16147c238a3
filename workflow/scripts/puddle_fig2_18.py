from vqmdp.experiments import puddle_baselines, puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import baselines as baseline_plots

setup(snakemake)
table = puddle_baselines.collect(snakemake.input.agents, snakemake.output.csv)
baseline_plots.value_functions_vs_maps(table, puddle_vq.uncompressed_table(snakemake.input.plain),
                                       snakemake.output.png)
