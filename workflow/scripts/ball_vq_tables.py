from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
ball.vq_tables(snakemake.input.maps, snakemake.input.tables, snakemake.input.vi,
               snakemake.params.n_parts, snakemake.params.ratios, snakemake.output)
