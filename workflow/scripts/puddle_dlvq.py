from vqmdp.experiments import puddle_layered
from vqmdp.jobs import setup

setup(snakemake)
puddle_layered.dlvq(snakemake.input.vq, snakemake.input.vqvi, snakemake.input.after,
                    snakemake.output.store, snakemake.output.csv, snakemake.params.n_layers)
