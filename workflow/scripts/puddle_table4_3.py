from vqmdp.experiments import puddle_layered, puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
puddle_layered.table4_3(snakemake.input.tuned, puddle_vq.uncompressed_table(snakemake.input.plain),
                        snakemake.output[0])
