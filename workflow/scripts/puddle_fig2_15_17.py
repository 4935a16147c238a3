from vqmdp.experiments import puddle_baselines
from vqmdp.experiments.puddle import load_solution
from vqmdp.jobs import setup
from vqmdp.plots import baselines as baseline_plots

setup(snakemake)
tiles = [puddle_baselines.load_tile_coding(p) for p in snakemake.input.tiles]
baseline_plots.tile_coded_values(tiles, snakemake.output.fig2_15)
baseline_plots.interpolated_values([load_solution(p)[:2] for p in snakemake.input.vi],
                                   snakemake.output.fig2_17)
