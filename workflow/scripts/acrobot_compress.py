from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
acrobot_vq.compress(snakemake.input.mdp, snakemake.input.vi, snakemake.output[0],
                    snakemake.params.n_codewords, snakemake.params.lloyd_max_iterations,
                    code=snakemake.params.code, measure=snakemake.wildcards.measure)
