from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
ball.value_iterate(snakemake.input[0], snakemake.output[0], snakemake.params.initial,
                   snakemake.params.max_sweeps, code=snakemake.params.code,
                   off_field=dict(snakemake.params.off_field))
