from vqmdp.baselines import plots
from vqmdp.experiments import puddle_baselines, puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
table = puddle_baselines.collect(snakemake.input.agents, snakemake.output.csv)
plots.value_functions_vs_maps(table, puddle_vq.uncompressed_table(snakemake.input.plain),
                              snakemake.output.png)
