from vqmdp import plots
from vqmdp.experiments import puddle
from vqmdp.jobs import setup

setup(snakemake)
solutions = [puddle.load_solution(p) for p in snakemake.input.vi]
plots.puddle_value_functions({n: V for n, V, _, _ in solutions}, snakemake.output.fig2_9)
plots.puddle_maps({n: pol for n, _, pol, _ in solutions}, snakemake.output.fig2_10,
                  terminal={n: term for n, _, _, term in solutions})
