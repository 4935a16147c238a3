from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
scoring_vq_eval.convergence_figure(list(snakemake.input), snakemake.output.csv,
                                   snakemake.output.png, snakemake.params.measure)
