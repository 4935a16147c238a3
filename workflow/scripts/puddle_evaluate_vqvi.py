from vqmdp.experiments import puddle_vqvi
from vqmdp.jobs import setup

setup(snakemake)
puddle_vqvi.evaluate_vqvi(snakemake.input.vq, snakemake.input.vqvi, snakemake.output[0],
                        **snakemake.params.evaluation)
