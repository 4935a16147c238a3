from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.size_efficiency_table(snakemake.input, snakemake.output[0])
