from vqmdp.baselines import plots
from vqmdp.experiments import puddle_baselines
from vqmdp.experiments.puddle import load_solution
from vqmdp.jobs import setup

setup(snakemake)
tiles = [puddle_baselines.load_tile_coding(p) for p in snakemake.input.tiles]
plots.tile_coded_values(tiles, snakemake.output.fig2_15)
plots.interpolated_values([load_solution(p)[:2] for p in snakemake.input.vi],
                          snakemake.output.fig2_17)
