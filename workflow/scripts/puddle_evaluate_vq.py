from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.evaluate(snakemake.input.vq, snakemake.output[0], **snakemake.params.evaluation)
