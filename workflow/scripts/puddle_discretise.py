from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.discretise(int(snakemake.wildcards.n), snakemake.output[0])
