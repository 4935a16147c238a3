from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_vq.cluster(snakemake.input.distortion, snakemake.output[0], snakemake.params.n_codewords,
                  snakemake.params.lloyd_max_iterations)
