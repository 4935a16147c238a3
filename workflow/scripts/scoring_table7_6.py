from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
i = snakemake.input
measures = ("state_value", "difference_count")
scoring_vq_eval.table7_6(i.tables, i.vi8, {m: i[f"vq8_{m}"] for m in measures},
                         {m: i[f"half_steps_{m}"] for m in measures}, snakemake.output[0],
                         e["n_trials"], e["seed"], e["max_decisions"])
