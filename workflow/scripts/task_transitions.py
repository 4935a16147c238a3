from vqmdp.experiments import task_vq
from vqmdp.jobs import setup

setup(snakemake)
task_vq.transitions(dict(snakemake.params.spec), snakemake.output[0], snakemake.wildcards.tname)
