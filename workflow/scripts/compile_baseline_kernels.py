from vqmdp.experiments.warmup_baselines import compile_baseline_kernels
from vqmdp.jobs import setup

setup(snakemake)
compile_baseline_kernels(snakemake.output[0])
