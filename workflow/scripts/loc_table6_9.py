from vqmdp.experiments import loc
from vqmdp.jobs import setup

setup(snakemake)
i, out = snakemake.input, snakemake.output
loc.table6_9(dict(snakemake.params.cfg), i.tables, i.vi, i.chosen[0] if i.chosen else None,
             snakemake.params.n_parts,
             out.table, out.figure, code=snakemake.params.code)
