import shutil

import pandas as pd

from vqmdp.experiments import acrobot_figures
from vqmdp.jobs import setup
from vqmdp.plots import acrobot as acrobot_plots

setup(snakemake)
inp, out = snakemake.input, snakemake.output
shutil.copyfile(inp.evaluation, out.table5_6)
shutil.copyfile(inp.times, out.table5_5_times)
acrobot_plots.vq_vs_maps(pd.read_csv(inp.evaluation), pd.read_csv(inp.table5_4), out.fig5_15)
acrobot_figures.vq_map_figures(inp.vq, snakemake.params.figures,
                               {name: out[name] for name in snakemake.params.figures})
