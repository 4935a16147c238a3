from vqmdp.experiments import puddle
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
solutions = [puddle.load_solution(p) for p in snakemake.input.vi]
puddle_plots.puddle_value_functions({n: V for n, V, _, _ in solutions}, snakemake.output.fig2_9)
puddle_plots.puddle_maps({n: pol for n, _, pol, _ in solutions}, snakemake.output.fig2_10,
                         terminal={n: term for n, _, _, term in solutions})
