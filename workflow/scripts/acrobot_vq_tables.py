import shutil

import pandas as pd

from vqmdp import plots_acrobot
from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
inp, out = snakemake.input, snakemake.output
shutil.copyfile(inp.evaluation, out.table5_6)
shutil.copyfile(inp.times, out.table5_5)
table = pd.read_csv(inp.evaluation)
plots_acrobot.vq_vs_maps(table, pd.read_csv(inp.table5_4), out.fig5_15)
grid, maps = acrobot_vq.load_vqmaps(inp.vq)
for name, c in snakemake.params.figures.items():
    number = name.replace("fig", "Fig. ").replace("_", ".")
    plots_acrobot.vq_map(grid, maps[c], out[name], f"N_c = {c} map ({number})")
