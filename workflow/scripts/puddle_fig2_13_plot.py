import pandas as pd

from vqmdp.experiments import puddle
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
puddle_plots.size_efficiency(pd.read_csv(snakemake.input[0]), snakemake.output[0],
                             thesis=puddle.THESIS_MINUS_J)
