from vqmdp.experiments.warmup import compile_kernels
from vqmdp.jobs import setup

setup(snakemake)
compile_kernels(snakemake.output[0])
