from vqmdp.experiments import summary
from vqmdp.jobs import setup

setup(snakemake)
summary.write_tables(snakemake.params.sources,
                     {t: snakemake.output[t] for t in summary.SUMMARY_TABLES})
