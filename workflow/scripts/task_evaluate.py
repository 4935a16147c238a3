from vqmdp.experiments import task_vq
from vqmdp.jobs import setup

setup(snakemake)
ev = snakemake.params.evaluation
task_vq.evaluate(snakemake.input.mdp, snakemake.input.vi, list(snakemake.input.vq),
                 snakemake.output[0], int(ev["episodes"]), int(ev["seed"]),
                 code=snakemake.params.code)
