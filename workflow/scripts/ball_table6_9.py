from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
c = snakemake.params.conditions
ball_vq.table6_9(snakemake.input.tables, snakemake.input.vi, snakemake.input.chosen,
                 snakemake.params.n_parts, snakemake.output[0], c["n_trials"],
                 snakemake.params.max_steps, c["seed"], c["noise"])
