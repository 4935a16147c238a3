from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
p = snakemake.params
puddle_vq.cluster(snakemake.input.distortion, snakemake.output[0], p.n_codewords,
                  p.lloyd_max_iterations, p.checkpoint_every_seconds, code=p.code)
