from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
puddle_figures.fig3_10(snakemake.input.vi, snakemake.input.vq, snakemake.params.n_codewords,
                       snakemake.output[0])
