from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
table = puddle_vq.entropy_vs_ratio(snakemake.input.vq, snakemake.input.vi, snakemake.input.plain,
                                   snakemake.output.csv, snakemake.params.minus_J_steps,
                                   snakemake.params.above_uncompressed)
puddle_plots.entropy_vs_ratio(table, snakemake.output.png)
