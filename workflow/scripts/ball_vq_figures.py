import os

from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
ball.vq_figures(snakemake.input.tables, snakemake.input.vi, os.path.dirname(os.path.dirname(snakemake.input.labels)),
                snakemake.params.n_parts, snakemake.output.fig6_16, snakemake.output.fig6_17)
