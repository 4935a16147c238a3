from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
i = snakemake.input
puddle_figures.fig4_7(i.vi, i.vq, i.vqvi, i.evaluation, i.before, snakemake.params.n_codewords,
                      snakemake.output[0])
