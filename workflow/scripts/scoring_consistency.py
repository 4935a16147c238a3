from vqmdp.experiments import scoring_consistency
from vqmdp.jobs import setup

setup(snakemake)
e = snakemake.params.evaluation
maps = snakemake.params.maps
scoring_consistency.consistency(snakemake.input.tables, snakemake.input.vi5, snakemake.output[0],
                                e["n_trials"], e["seed"], e["max_decisions"],
                                vi8=maps.get("vi8"), vq_manifest=maps.get("vq8"),
                                half_steps_csv=maps.get("half_steps"))
