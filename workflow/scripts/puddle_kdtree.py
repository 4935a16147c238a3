from vqmdp.baselines import tree
from vqmdp.experiments import puddle_kdtree
from vqmdp.jobs import setup

setup(snakemake)
p, ev = snakemake.params, snakemake.params.evaluation
puddle_kdtree.kdtree_maps(snakemake.input.vi, snakemake.input.distortion, snakemake.output.store,
                          snakemake.output.csv, tree.thesis_node_counts(p.max_leaf_nodes, 2),
                          ev["starts_per_axis"], ev["seed"], ev["max_steps"], code=p.code)
