from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
plain = puddle_vq.uncompressed_table(snakemake.input.plain)
table = puddle_vq.blocking_comparison(snakemake.input.vq, plain, snakemake.output.csv)
puddle_plots.blocking_comparison(table, plain, snakemake.output.png)
