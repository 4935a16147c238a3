from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
puddle_figures.fig2_11(snakemake.input.vi, snakemake.params.starts, snakemake.params.seed,
                       snakemake.output[0])
