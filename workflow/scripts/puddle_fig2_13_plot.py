import pandas as pd

from vqmdp import plots
from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
plots.size_efficiency(pd.read_csv(snakemake.input[0]), snakemake.output[0],
                      thesis=puddle.THESIS_MINUS_J)
