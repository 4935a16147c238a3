from vqmdp.experiments import goalkeeper_vq
from vqmdp.jobs import setup

setup(snakemake)
vq, ev = snakemake.params.vq, snakemake.params.evaluation
goalkeeper_vq.compress(snakemake.input.tables, snakemake.input.vi, snakemake.output.compression,
                       snakemake.output.blockings, vq["n_parts"], vq["min_elements"],
                       vq["max_elements"], vq["n_blockings"], ev["n_trials"], ev["max_steps"],
                       ev["seed"])
