from vqmdp.experiments import puddle_layered
from vqmdp.jobs import setup

setup(snakemake)
p = snakemake.params
puddle_layered.tune(snakemake.input.mdp, snakemake.input.vi, snakemake.input.distortion,
                    snakemake.input.target, snakemake.output.store, snakemake.output.csv,
                    p.n_codewords, p.lloyd_max_iterations, p.vqvi_max_sweeps, p.theta,
                    n_layers=p.n_layers, code=p.code, **p.evaluation)
