from vqmdp.experiments import scoring
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
scoring.tables6_15_16(snakemake.input.tables, snakemake.input.vi8, snakemake.output.table6_15,
                      snakemake.output.table6_16, e["n_trials"], e["seed"], e["max_decisions"])
