from vqmdp.experiments import scoring_vi
from vqmdp.jobs import setup

setup(snakemake)
v = snakemake.params.vi8
scoring_vi.value_iterate8(
    snakemake.input[0], v["store_dir"], snakemake.output[0],
    {"tables": scoring_vi.operator_identity(snakemake.input[0]), "code": snakemake.params.code,
     "config": snakemake.params.config},
    stop_delta_steps=v["stop_delta_steps"], max_sweeps=v["max_sweeps"], restart=v["restart"],
    scheduler=v["scheduler"], slabs_per_task=v["slabs_per_task"],
    evaluation_sweeps=v["evaluation_sweeps"])
