from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.entropy_table(snakemake.input, snakemake.output[0])
