from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
p = snakemake.params
puddle_figures.fig3_12_13(snakemake.input.table, p.vi, p.vq, p.trails, p.evaluation,
                          snakemake.output.fig3_12, snakemake.output.fig3_13)
