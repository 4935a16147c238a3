from vqmdp.experiments import acrobot
from vqmdp.jobs import setup

setup(snakemake)
acrobot.value_iterate(snakemake.input[0], snakemake.output[0], snakemake.params.theta,
                      snakemake.params.max_sweeps, code=snakemake.params.code)
