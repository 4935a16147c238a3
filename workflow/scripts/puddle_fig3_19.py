from vqmdp.experiments import puddle_figures
from vqmdp.jobs import setup

setup(snakemake)
puddle_figures.fig3_19(snakemake.input.vq_maps, snakemake.input.plain, snakemake.input.vi,
                       snakemake.input.vq, snakemake.params.n, snakemake.output.png,
                       snakemake.output.csv)
