from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
ev = snakemake.params.evaluation
ball.compress_blocking(snakemake.input.tables, snakemake.input.vi,
                       ball.parse_blocking(snakemake.wildcards.blocking), snakemake.output.maps,
                       snakemake.output.labels, snakemake.params.n_parts, ev["n_trials"],
                       ev["max_steps"], ev["seed"], ev["start_distribution"])
