from vqmdp.experiments import acrobot
from vqmdp.jobs import setup

setup(snakemake)
acrobot.transitions(acrobot.grid_from(snakemake.params.grid), snakemake.output[0],
                    snakemake.params.substeps, code=snakemake.params.code)
