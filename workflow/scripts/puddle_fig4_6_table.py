import pandas as pd

from vqmdp.experiments import puddle_vqvi
from vqmdp.jobs import setup

setup(snakemake)
puddle_vqvi.vqvi_table(pd.read_csv(snakemake.input.vq), snakemake.input.after, snakemake.output[0])
