from vqmdp.experiments import ball_vq
from vqmdp.jobs import setup

setup(snakemake)
m, ev = snakemake.params.thesis_map, snakemake.params.evaluation
ball_vq.thesis_map(snakemake.input.tables, snakemake.input.vi, m["blocking"], m["n_codewords"],
                   snakemake.params.n_parts, m["n_trials"], ev["max_steps"], ev["seed"],
                   snakemake.output[0])
