from pathlib import Path

from vqmdp.experiments import mapsearch
from vqmdp.jobs import setup

setup(snakemake)
mapsearch.compress(snakemake.input.vi, Path(snakemake.output.png).parent,
                   max_loss=float(snakemake.wildcards.loss))
