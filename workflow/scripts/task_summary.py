from vqmdp.experiments import task_vq
from vqmdp.jobs import setup

setup(snakemake)
task_vq.summary(snakemake.input[0], snakemake.output.summary, snakemake.output.smallest,
                snakemake.output.plot, snakemake.params.threshold)
