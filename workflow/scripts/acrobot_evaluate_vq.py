from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
acrobot_vq.evaluate_vqmaps(snakemake.input[0], snakemake.output.table5_5,
                           snakemake.output.table5_6, snakemake.params.max_time)
