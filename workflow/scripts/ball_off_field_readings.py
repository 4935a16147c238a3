from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
ball_vq.collect_readings(snakemake.input, snakemake.output[0])
