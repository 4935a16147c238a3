from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.bitstring(snakemake.input[0], snakemake.output[0])
