from vqmdp.experiments import goalkeeper
from vqmdp.jobs import setup

setup(snakemake)
t = snakemake.params.tables
goalkeeper.build_tables(snakemake.params.grid, snakemake.params.grid["action_set"],
                        snakemake.output.store, snakemake.output.robot, snakemake.output.ball,
                        t["robot_samples"], t["ball_samples"], t["cutoff"], t["seed"])
