from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup
from vqmdp.plots import baselines as baseline_plots

setup(snakemake)
trees = {k: puddle_baselines.load_tree(snakemake.input.trees, k) for k in snakemake.params.n_nodes}
baseline_plots.tree_policies(trees, snakemake.output[0])
