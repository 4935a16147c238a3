from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.evaluate(snakemake.input.vi, snakemake.output[0], **snakemake.params.evaluation)
