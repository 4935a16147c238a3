from vqmdp.experiments import ball, ball_vq
from vqmdp.jobs import setup

setup(snakemake)
out, ev = snakemake.output, snakemake.params.evaluation
ball.fig6_10(snakemake.input.vi, out.fig6_10_csv, out.fig6_10_times)
ball.table6_4(snakemake.input.tables, snakemake.input.vi, out.table6_4_times)
ball.sweeps_table(snakemake.input.vi, out.table6_4_sweeps)
ball.evaluate(snakemake.input.vi, out.evaluation, ev["n_trials"], ev["max_steps"], ev["seed"])
ball_vq.table6_5(snakemake.input.vi, out.table6_5)
ball_vq.dp_figures(snakemake.input.vi, out.fig6_10, out.fig6_11, out.fig6_12, out.fig6_13,
                ev["max_steps"], ev["seed"])
