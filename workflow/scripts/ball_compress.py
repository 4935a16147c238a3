from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
ev = snakemake.params.evaluation
ball_vq.compress_blocking(
    snakemake.input.tables, snakemake.input.vi,
    ball_vq.parse_blocking(snakemake.wildcards.blocking), snakemake.output.maps,
    snakemake.output.labels, snakemake.params.n_parts, ev["n_trials"], ev["max_steps"],
    ev["seed"], ev["start_distribution"])
