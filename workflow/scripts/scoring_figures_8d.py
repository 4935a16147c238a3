from vqmdp.experiments import scoring_figures
from vqmdp.jobs import setup

setup(snakemake)
scoring_figures.figures_8d(snakemake.input.tables, snakemake.input.vi8, snakemake.output.fig6_25,
                           snakemake.output.fig6_28_29, snakemake.params.max_decisions)
