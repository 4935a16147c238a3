from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.value_iterate(snakemake.input.mdp, snakemake.output[0], **snakemake.params.value_iteration,
                     code=snakemake.params.code)
