from vqmdp.experiments import scoring
from vqmdp.jobs import setup

setup(snakemake)
t = snakemake.params.tables
scoring.build_tables(snakemake.params.grid, snakemake.output.store, snakemake.output.table6_13,
                     snakemake.output.states, t["robot_samples"], t["ball_samples"], t["cutoff"],
                     t["seed"], t["zeta"], t.get("reverse_test", "seen_majority"),
                     snakemake.output.readings)
