from vqmdp.experiments import scoring_vq
from vqmdp.jobs import setup

setup(snakemake)
v = snakemake.params.vq8
scoring_vq.compress8(
    snakemake.input.vi8, snakemake.input.tables, v["store_dir"], snakemake.output[0],
    measure=snakemake.wildcards.measure, start=snakemake.wildcards.start,
    n_codewords=v["n_codewords"], max_iterations=v["max_iterations"],
    checkpoint_seconds=v["checkpoint_seconds"], parts={"code": snakemake.params.code},
    restart=v["restart"])
