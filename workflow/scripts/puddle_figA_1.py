from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
share = snakemake.params.share
puddle_figures.figA_1(share["n"], share["cell"], share["successor"], snakemake.output[0])
