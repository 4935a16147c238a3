from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.collect(snakemake.input, snakemake.output[0])
