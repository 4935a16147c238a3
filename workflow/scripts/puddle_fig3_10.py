from vqmdp import plots
from vqmdp.experiments import puddle, puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
n, _, policy, terminal = puddle.load_solution(snakemake.input.vi)
c = snakemake.params.n_codewords
maps = {}
for path in snakemake.input.vq:
    vqmap = puddle_vq.load_vqmaps(path)[c]
    wy, wx = vqmap.blocking.widths
    maps[f"(w_x, w_y) = ({wx}, {wy})"] = vqmap
plots.vq_structure(policy, terminal, n, maps, snakemake.output[0],
                   f"VQ maps of the N = {n}$^2$ map, N_c = {c} (Fig. 3.10)")
