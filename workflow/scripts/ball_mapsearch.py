from vqmdp.experiments import mapsearch
from vqmdp.jobs import setup

setup(snakemake)
mapsearch.run_job(snakemake.input.vi, snakemake.output.png, snakemake.wildcards.loss,
                  dict(snakemake.params.model_options))
