import pandas as pd

from vqmdp import plots, store
from vqmdp.experiments import puddle, puddle_vq
from vqmdp.jobs import setup
from vqmdp.vq.vqmap import VQMap

setup(snakemake)
n, _, _, terminal = puddle.load_solution(snakemake.input.vi)
c = snakemake.params.n_codewords
before = puddle_vq.load_vqmaps(snakemake.input.vq)[c]
after = pd.read_csv(snakemake.input.evaluation)
prior = pd.read_csv(snakemake.input.before).set_index("n_codewords").loc[c]
maps = [(before.to_policy(), n, terminal,
         f"(a) PNN + Lloyd: {before.size_bits} bit, -J = {prior['minus_J_steps']:.2f}, "
         f"{int(prior['capped_runs'])} capped")]
for label, method in (("(b) Fig. 4.4 (free)", "free"), ("(c) Fig. 4.5 (monotone)", "monotone")):
    vqmap = VQMap(before.omega, store.read_array(snakemake.input.vqvi, f"codebook_{method}_{c}"),
                  before.blocking, before.n_actions)
    row = after[(after["n_codewords"] == c) & (after["method"] == method)].iloc[0]
    maps.append((vqmap.to_policy(), n, terminal,
                 f"{label}: -J = {row['minus_J_steps']:.2f}, {int(row['capped_runs'])} capped"))
plots.map_row(maps, snakemake.output[0],
              f"The N = {n}$^2$, N_c = {c} VQ map before and after value iteration (Fig. 4.7)")
