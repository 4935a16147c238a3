from vqmdp.experiments import acrobot_figures, acrobot_vq
from vqmdp.jobs import setup
from vqmdp.plots import acrobot as acrobot_plots

setup(snakemake)
inp, out = snakemake.input, snakemake.output
measures = snakemake.params.measures
table = acrobot_vq.table7_5(dict(zip(measures, inp.evaluation)), out.table7_5)
acrobot_figures.fig7_3(dict(zip(measures, inp.vq)), out.fig7_3)
acrobot_plots.measure_times(table, out.fig7_4)
