from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
scoring_vq_eval.export_chosen(snakemake.input.vq8, snakemake.input.half_steps,
                              snakemake.output.bin, snakemake.output.json)
