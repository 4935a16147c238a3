from vqmdp.experiments import scoring_consistency
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
i = snakemake.input
scoring_consistency.consistency(i.tables, i.vi5, snakemake.output[0], e["n_trials"], e["seed"],
                                e["max_decisions"], vi8=i.get("vi8"), vq_manifest=i.get("vq8"),
                                half_steps_csv=i.get("half_steps"))
