from vqmdp.experiments import puddle_vqvi
from vqmdp.jobs import setup

setup(snakemake)
puddle_vqvi.vq_value_iterate(snakemake.input.mdp, snakemake.input.vi, snakemake.input.vq,
                             snakemake.output[0], snakemake.params.max_sweeps, snakemake.params.theta,
                             code=snakemake.params.code,
                             checkpoint_every_seconds=snakemake.params.checkpoint_every_seconds)
