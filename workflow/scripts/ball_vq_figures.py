from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
ball_vq.vq_figures(snakemake.input.tables, snakemake.input.vi, snakemake.input.labels,
                   snakemake.params.n_parts, snakemake.output.fig6_16, snakemake.output.fig6_17)
