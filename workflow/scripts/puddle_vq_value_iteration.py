from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.vq_value_iterate(snakemake.input.mdp, snakemake.input.vi, snakemake.input.vq,
                           snakemake.output[0], snakemake.params.max_sweeps, snakemake.params.theta)
