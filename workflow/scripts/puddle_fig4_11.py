from vqmdp import plots
from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
table = puddle_vq.entropy_vs_ratio(snakemake.input.vq, snakemake.input.vi, snakemake.input.plain,
                                   snakemake.output.csv, snakemake.params.minus_J_steps,
                                   snakemake.params.above_uncompressed)
plots.entropy_vs_ratio(table, snakemake.output.png)
