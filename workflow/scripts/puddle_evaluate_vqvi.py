from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.evaluate_vqvi(snakemake.input.vq, snakemake.input.vqvi, snakemake.output[0],
                        **snakemake.params.evaluation)
