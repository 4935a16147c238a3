from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
puddle_plots.ratio_limit(puddle_vq.ratio_limit_table(snakemake.params.n, snakemake.output.csv),
                         snakemake.output.png)
