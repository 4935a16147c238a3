from vqmdp.experiments import scoring
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
scoring.table6_14(snakemake.input.tables, snakemake.input.vi5, snakemake.output[0],
                  e["n_trials"], e["seed"], e["max_decisions"],
                  vi8_path=snakemake.params.vi8)
