from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
w = snakemake.wildcards
puddle_vq.distortions(snakemake.input.mdp, snakemake.input.vi, snakemake.output[0],
                      measure=w.distortion, wx=int(w.wx), wy=int(w.wy),
                      code=snakemake.params.code)
