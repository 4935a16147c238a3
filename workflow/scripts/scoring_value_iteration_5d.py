from vqmdp.experiments import scoring
from vqmdp.jobs import setup

setup(snakemake)
scoring.value_iterate5(snakemake.input[0], snakemake.output.store, snakemake.params.initial,
                       snakemake.params.max_sweeps, code=snakemake.params.code)
scoring.convergence_table(snakemake.output.store, snakemake.output.convergence)
