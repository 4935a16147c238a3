from vqmdp.experiments import loc
from vqmdp.jobs import setup

setup(snakemake)
out = snakemake.output
loc.errors(dict(snakemake.params.cfg), out.errors, out.kidnap, out.figure)
