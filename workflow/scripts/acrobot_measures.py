from vqmdp import plots_acrobot
from vqmdp.experiments import acrobot_vq
from vqmdp.jobs import setup

setup(snakemake)
inp, out = snakemake.input, snakemake.output
measures = snakemake.params.measures
table = acrobot_vq.table7_5(dict(zip(measures, inp.evaluation)), out.table7_5)
codewords = {}
for m, path in zip(measures, inp.vq):
    grid, maps = acrobot_vq.load_vqmaps(path)
    codewords[m.replace("_", " ")] = maps[min(maps)].codebook[0]
plots_acrobot.measure_codewords(grid, codewords, out.fig7_3)
plots_acrobot.measure_times(table, out.fig7_4)
