from vqmdp import plots
from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
plots.ratio_limit(puddle_vq.ratio_limit_table(snakemake.params.n, snakemake.output.csv),
                  snakemake.output.png)
