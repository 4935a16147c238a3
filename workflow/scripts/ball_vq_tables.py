from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
ball_vq.vq_tables(snakemake.input.maps, snakemake.input.tables, snakemake.input.vi,
                  snakemake.params.n_parts, snakemake.params.ratios, snakemake.output)
