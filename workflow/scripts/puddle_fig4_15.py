from vqmdp.experiments import puddle_layered, puddle_vq
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
plain = puddle_vq.uncompressed_table(snakemake.input.plain)
table = puddle_layered.fig4_15_table(snakemake.input.dlvq, plain, snakemake.output.fig4_15)
puddle_layered.table4_2(table, plain, snakemake.output.table4_2)
puddle_plots.dlvq_size_efficiency(table, plain, snakemake.output.png)
