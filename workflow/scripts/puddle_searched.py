from vqmdp.baselines import tree
from vqmdp.experiments import puddle_searched
from vqmdp.jobs import setup

setup(snakemake)
p, ev = snakemake.params, snakemake.params.evaluation
puddle_searched.searched_maps(snakemake.input.vi, snakemake.output.store, snakemake.output.csv,
                              snakemake.output.screened, p.n_codewords,
                              tree.thesis_node_counts(p.max_leaf_nodes, 2),
                              lloyd_max_iterations=p.lloyd_max_iterations,
                              vqvi_sweeps=p.vqvi_sweeps, vqvi_maps=p.vqvi_maps,
                              starts_per_axis=ev["starts_per_axis"],
                              seed=ev["seed"], max_steps=ev["max_steps"], code=p.code,
                              **dict(p.search))
