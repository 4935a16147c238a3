import pandas as pd

from vqmdp import plots_acrobot
from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
out = snakemake.output
table = acrobot_vq.evaluate_vqmaps(snakemake.input.vq, out.table5_5, out.table5_6,
                                snakemake.params.max_time)
plots_acrobot.vq_vs_maps(table, pd.read_csv(snakemake.input.table5_4), out.fig5_15)
grid, maps = acrobot_vq.load_vqmaps(snakemake.input.vq)
for name, c in snakemake.params.figures.items():
    plots_acrobot.vq_map(grid, maps[c], out[name], f"N_c = {c} map ({name.replace('fig', 'Fig. ').replace('_', '.')})")
