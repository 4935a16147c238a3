from vqmdp.experiments import goalkeeper
from vqmdp.jobs import setup

setup(snakemake)
goalkeeper.value_iterate(snakemake.input[0], snakemake.output[0], snakemake.params.initial,
                         snakemake.params.max_sweeps, code=snakemake.params.code)
