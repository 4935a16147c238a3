from vqmdp.baselines import plots
from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup

setup(snakemake)
trees = {k: puddle_baselines.load_tree(snakemake.input.trees, k) for k in snakemake.params.n_nodes}
plots.tree_policies(trees, snakemake.output[0])
