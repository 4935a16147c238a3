import os

from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
labels_dir = os.path.dirname(os.path.dirname(snakemake.input.labels))
ball_vq.vq_figures(snakemake.input.tables, snakemake.input.vi, labels_dir,
                   snakemake.params.n_parts, snakemake.output.fig6_16, snakemake.output.fig6_17)
