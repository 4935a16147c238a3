from vqmdp.experiments import overview
from vqmdp.jobs import setup

setup(snakemake)
stores = snakemake.input
overview.fig1_14(stores.puddle, stores.acrobot or None, stores.ball or None, snakemake.output[0])
