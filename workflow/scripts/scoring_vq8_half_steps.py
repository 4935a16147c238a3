from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
scoring_vq_eval.half_step_table(snakemake.input.tables, snakemake.input.vi8, snakemake.input.vq8,
                                snakemake.output[0], e["n_trials"], e["seed"], e["max_decisions"])
