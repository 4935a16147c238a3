from vqmdp.experiments import acrobot
from vqmdp.jobs import setup

setup(snakemake)
acrobot.table5_4(snakemake.input, snakemake.output[0])
