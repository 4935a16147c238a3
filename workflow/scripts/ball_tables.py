from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
t = snakemake.params.tables
ball.build_tables(snakemake.params.grid, snakemake.output.store, snakemake.output.robot,
                  snakemake.output.ball, t["robot_samples"], t["ball_samples"], t["cutoff"],
                  t["seed"])
