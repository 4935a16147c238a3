from vqmdp.experiments.warmup_ball import compile_ball_kernels
from vqmdp.jobs import setup

setup(snakemake)
compile_ball_kernels(snakemake.output[0])
