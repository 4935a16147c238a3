from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
inp = snakemake.input
table = snakemake.wildcards.table
acrobot_vq.robustness(inp.vi, inp.vq, inp.maps, inp.vq_evaluation, snakemake.output[0],
                      acrobot_vq.PARAMETER_ERRORS[table], snakemake.params.max_time)
