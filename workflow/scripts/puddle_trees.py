from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup

setup(snakemake)
ev = snakemake.params.evaluation
puddle_baselines.trees(snakemake.input.distortion, snakemake.output.store, snakemake.output.csv,
                       snakemake.params.max_nodes, ev["starts_per_axis"], ev["seed"],
                       ev["max_steps"], code=snakemake.params.code)
