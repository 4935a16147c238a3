from vqmdp.experiments import scoring_figures
from vqmdp.jobs import setup

setup(snakemake)
scoring_figures.fig6_24(snakemake.input[0], snakemake.output.csv, snakemake.output.times,
                        snakemake.output.png)
