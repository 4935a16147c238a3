import pandas as pd

from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
puddle_plots.vqvi_size_efficiency(pd.read_csv(snakemake.input.table),
                                  puddle_vq.uncompressed_table(snakemake.input.plain),
                                  snakemake.output[0])
