from vqmdp import plots
from vqmdp.experiments import puddle
from vqmdp.jobs import setup
from vqmdp.sim import puddle as sim

setup(snakemake)
n, _, policy, terminal = puddle.load_solution(snakemake.input.vi)
paths = {name: sim.trajectory(policy, n, start, seed=snakemake.params.seed + k)
         for k, (name, start) in enumerate(snakemake.params.starts.items())}
plots.puddle_trajectories(policy, n, paths, snakemake.output[0], terminal)
