from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
puddle.transitions(int(snakemake.wildcards.n), snakemake.output[0], **snakemake.params.transitions)
