from vqmdp.experiments import task_vq
from vqmdp.jobs import setup

setup(snakemake)
vi = snakemake.params.vi
task_vq.value_iterate(snakemake.input[0], snakemake.output[0], float(vi["theta"]),
                      int(vi["max_sweeps"]), code=snakemake.params.code)
