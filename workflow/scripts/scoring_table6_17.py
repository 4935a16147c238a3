from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
i = snakemake.input
scoring_vq_eval.table6_17(i.tables, i.vi8, i.vi5, i.vq8, i.half_steps, snakemake.output[0],
                          e["n_trials"], e["seed"], e["max_decisions"])
