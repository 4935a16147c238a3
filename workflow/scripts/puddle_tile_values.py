from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup

setup(snakemake)
puddle_baselines.tile_values(int(snakemake.wildcards.n), snakemake.output[0],
                             snakemake.params.value_iteration, snakemake.params.transitions,
                             plain_vi=snakemake.input.plain, code=snakemake.params.code)
