from vqmdp.experiments import goalkeeper
from vqmdp.jobs import setup

setup(snakemake)
out, ev = snakemake.output, snakemake.params.evaluation
goalkeeper.tableC_2(snakemake.input.tables, snakemake.input.vi, out.tableC_2)
goalkeeper.figC_4(snakemake.input.vi, out.figC_4_csv, out.figC_4_times)
goalkeeper.evaluate(snakemake.input.vi, out.evaluation, ev["n_trials"], ev["max_steps"],
                    ev["seed"])
goalkeeper.figures(snakemake.input.vi, out.figC_4, out.figC_5, out.figC_6, ev["max_steps"])
