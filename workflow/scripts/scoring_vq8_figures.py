from vqmdp.experiments import scoring_vq_eval
from vqmdp.jobs import setup

setup(snakemake)
i, o = snakemake.input, snakemake.output
scoring_vq_eval.figures(i.tables, i.vi8, i.vq8, i.half_steps, o.fig6_31, o.fig6_32, o.fig6_33,
                        snakemake.params.max_decisions)
