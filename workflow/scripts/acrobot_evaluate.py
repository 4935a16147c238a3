from vqmdp.experiments import acrobot
from vqmdp.jobs import setup

setup(snakemake)
acrobot.evaluate(snakemake.input[0] if snakemake.input else None, snakemake.output[0],
                 snakemake.params.max_time, name=snakemake.wildcards.map)
