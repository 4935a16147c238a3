from vqmdp.experiments import scoring_figures
from vqmdp.jobs import setup

setup(snakemake)
scoring_figures.figures_5d(snakemake.input.tables, snakemake.input.vi5, snakemake.output.fig6_26,
                           snakemake.output.map5, snakemake.params.max_decisions)
